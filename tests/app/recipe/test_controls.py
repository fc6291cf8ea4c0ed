"""Every control node, built from its declaration and ticked with small scripted children."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pytest
from py_trees import behaviours
from py_trees.behaviour import Behaviour
from py_trees.common import Status

from drivers.mock import ManualClock
from vfgrasp_bt.app.recipe.controls import CONTROLS, control
from vfgrasp_bt.app.recipe.timeout import ClockTimeout

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING


class Steps(Behaviour):
    """Returns `script` one status per tick (across runs), then `eventually`; counts runs."""

    def __init__(self, name: str, script: str, eventually: str = ""):
        super().__init__(name=name)
        self.script = [{"S": S, "F": F, "R": R}[c] for c in script]
        self.eventually = {"S": S, "F": F, "R": R}[eventually or script[-1]]
        self.ticks = 0
        self.runs = 0
        self.stops: list[Status] = []

    def initialise(self) -> None:
        self.runs += 1

    def update(self) -> Status:
        self.ticks += 1
        return self.script.pop(0) if self.script else self.eventually

    def terminate(self, new_status: Status) -> None:
        self.stops.append(new_status)


def build(tag: str, children: list[Behaviour], **params: Any) -> Behaviour:
    c = CONTROLS[tag]
    values: dict[str, Any] = {p.name: p.default for p in c.params if not p.required}
    values.update(params)
    return c.build(tag, values, children)


def tick(node: Behaviour, n: int = 1) -> list[Status]:
    out = []
    for _ in range(n):
        node.tick_once()
        out.append(node.status)
    return out


def tick_until_done(node: Behaviour, max_ticks: int = 20) -> list[Status]:
    out: list[Status] = []
    while len(out) < max_ticks and (not out or out[-1] == R):
        out += tick(node)
    return out


def test_every_control_is_declared_with_kind_doc_and_flow():
    assert set(CONTROLS) == {"sequence", "selector", "parallel", "retry", "timeout", "repeat", "inverter",
                             "failure_is_success", "success_is_failure", "running_is_failure",
                             "running_is_success", "failure_is_running", "success_is_running", "one_shot"}
    for tag, c in CONTROLS.items():
        assert c.tag == tag and c.kind in ("composite", "decorator") and c.doc.endswith(".")
        assert all(f in ("succ", "fail", "both", "start", "never") for f in c.flow)
        assert c.param_map() == {p.name: p for p in c.params}
    assert control("retry") is CONTROLS["retry"] and control("nope") is None


def test_memory_sequence_resumes_at_the_running_child():
    a, b = Steps("a", "S"), Steps("b", "RS")
    seq = build("sequence", [a, b], memory=True)
    assert tick(seq, 2) == [R, S]
    assert (a.ticks, b.ticks) == (1, 2)


def test_reactive_sequence_reticks_from_the_first_child():
    a, b = Steps("a", "SF"), Steps("b", "R")
    seq = build("sequence", [a, b], memory=False)
    assert tick(seq, 2) == [R, F]
    assert (a.ticks, b.ticks) == (2, 1)
    assert b.stops == [Status.INVALID]  # the running child was stopped when a failed


def test_sequence_fails_at_the_first_failure():
    a, b, c = Steps("a", "S"), Steps("b", "F"), Steps("c", "S")
    assert tick(build("sequence", [a, b, c], memory=True)) == [F]
    assert c.ticks == 0


def test_selector_succeeds_at_the_first_success():
    a, b, c = Steps("a", "F"), Steps("b", "S"), Steps("c", "S")
    sel = build("selector", [a, b, c], memory=True)
    assert tick(sel) == [S]
    assert (a.ticks, b.ticks, c.ticks) == (1, 1, 0)


def test_memory_selector_does_not_retick_an_earlier_failure():
    a, b = Steps("a", "F", "S"), Steps("b", "RF")
    sel = build("selector", [a, b], memory=True)
    assert tick(sel, 2) == [R, F]
    assert a.ticks == 1


def test_reactive_selector_lets_a_higher_priority_child_take_over():
    a, b = Steps("a", "FS"), Steps("b", "R")
    sel = build("selector", [a, b], memory=False)
    assert tick(sel, 2) == [R, S]
    assert b.stops == [Status.INVALID]


def test_parallel_success_on_all_waits_for_every_child():
    a, b = Steps("a", "S"), Steps("b", "RRS")
    par = build("parallel", [a, b], policy="success_on_all")
    assert tick(par, 3) == [R, R, S]
    assert a.ticks == 1  # synchronise: a succeeded and is not re-ticked


def test_parallel_success_on_all_without_synchronise_reticks():
    a, b = Steps("a", "S"), Steps("b", "RRS")
    par = build("parallel", [a, b], policy="success_on_all", synchronise=False)
    assert tick(par, 3) == [R, R, S]
    assert a.ticks == 3


def test_parallel_success_on_one_stops_the_others():
    a, b = Steps("a", "RS"), Steps("b", "R")
    par = build("parallel", [a, b], policy="success_on_one")
    assert tick(par, 2) == [R, S]
    assert b.stops == [Status.INVALID]


@pytest.mark.parametrize("policy", ["success_on_all", "success_on_one"])
def test_parallel_fails_on_any_failure(policy):
    a, b = Steps("a", "R"), Steps("b", "RF")
    assert tick(build("parallel", [a, b], policy=policy), 2) == [R, F]
    assert a.stops == [Status.INVALID]


@pytest.mark.parametrize("attempts, script, runs, result", [
    (3, "F", 3, F),     # always failing: exactly `attempts` runs, then FAILURE
    (3, "FFS", 3, S),   # the third run succeeds
    (1, "F", 1, F),     # attempts: 1 means no retry
    (5, "FS", 2, S),
])
def test_retry_runs_the_child_at_most_attempts_times(attempts, script, runs, result):
    child = Steps("c", script)
    retry = build("retry", [child], attempts=attempts)
    statuses = tick_until_done(retry)
    assert statuses[-1] == result and statuses[:-1] == [R] * (len(statuses) - 1)
    assert child.runs == runs and len(statuses) == runs


def test_retry_counts_failures_of_a_running_child_too():
    child = Steps("c", "RFRF")
    assert tick(build("retry", [child], attempts=2), 4) == [R, R, R, F]
    assert child.runs == 2


def test_repeat_needs_count_successes_and_fails_on_failure():
    child = behaviours.StatusQueue("c", queue=[R, S, R], eventually=S)
    rep = build("repeat", [child], count=2)
    assert tick(rep, 4) == [R, R, R, S]
    every_other = build("repeat", [behaviours.SuccessEveryN("n", n=2)], count=2)
    assert tick(every_other) == [F]  # SuccessEveryN fails on the first tick
    failing = build("repeat", [Steps("c", "SF")], count=3)
    assert tick(failing, 2) == [R, F]


def test_timeout_builds_the_cell_clock_timeout():
    node = build("timeout", [Steps("c", "R")], duration_s=1.5)
    assert isinstance(node, ClockTimeout) and node.duration_s == 1.5
    clock = ManualClock()
    node.setup(clock=clock)
    assert tick(node) == [R]
    clock.advance(1.5)
    assert tick(node) == [F]


@pytest.mark.parametrize("tag, child_status, expected", [
    ("inverter", S, F), ("inverter", F, S), ("inverter", R, R),
    ("failure_is_success", F, S), ("failure_is_success", S, S), ("failure_is_success", R, R),
    ("success_is_failure", S, F), ("success_is_failure", F, F), ("success_is_failure", R, R),
    ("running_is_failure", R, F), ("running_is_failure", S, S), ("running_is_failure", F, F),
    ("running_is_success", R, S), ("running_is_success", S, S), ("running_is_success", F, F),
    ("failure_is_running", F, R), ("failure_is_running", S, S), ("failure_is_running", R, R),
    ("success_is_running", S, R), ("success_is_running", F, F), ("success_is_running", R, R),
])
def test_status_mapping_decorators(tag, child_status, expected):
    child = behaviours.StatusQueue("c", queue=[child_status], eventually=child_status)
    assert tick(build(tag, [child])) == [expected]


def test_status_mapping_decorators_agree_with_their_declared_flow():
    """A decorator that can never end with SUCCESS / FAILURE says so in `flow`."""
    finals: dict[str, set[Status]] = {}
    for tag, c in CONTROLS.items():
        if c.kind != "decorator" or c.params:
            continue
        finals[tag] = set()
        for st in (S, F, R):
            node = build(tag, [behaviours.StatusQueue("c", queue=[st], eventually=st)])
            node.tick_once()
            finals[tag].add(node.status)
        flow: Mapping[Status, str] = {S: c.flow[0], F: c.flow[1]}
        for st, how in flow.items():
            assert (how == "never") == (st not in finals[tag]), (tag, st)


def test_running_is_failure_stops_the_child():
    child = Steps("c", "R")
    assert tick(build("running_is_failure", [child])) == [F]
    assert child.stops == [Status.INVALID]


def test_one_shot_on_success_retries_failures_then_bounces():
    child = Steps("c", "FSF")
    shot = build("one_shot", [child], on="success")
    assert tick(shot, 4) == [F, S, S, S]
    assert child.ticks == 2


def test_one_shot_on_completion_keeps_the_first_result():
    child = Steps("c", "RFS")
    shot = build("one_shot", [child], on="completion")
    assert tick(shot, 4) == [R, F, F, F]
    assert child.ticks == 2


def test_composite_params_are_declared_required_where_there_is_no_safe_default():
    assert CONTROLS["sequence"].param_map()["memory"].required
    assert CONTROLS["parallel"].param_map()["policy"].required
    assert CONTROLS["parallel"].param_map()["synchronise"].default is True
    assert CONTROLS["one_shot"].param_map()["on"].default == "success"
    assert CONTROLS["retry"].param_map()["attempts"].coerce(3) == 3
