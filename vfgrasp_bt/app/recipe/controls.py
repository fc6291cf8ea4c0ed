"""The control nodes a recipe can use: composites (`children:`) and decorators (`child:`).

Each is declared like a behaviour (parameters with type, default, unit, range, doc), so the loader
validates them with the same machinery and `vfgrasp behaviours` documents them. They build on
py_trees' composites and decorators; only `timeout` is our own (it runs on the cell clock).
`flow` says, for the data-flow check, which keys a decorator guarantees after SUCCESS and after
FAILURE in terms of its child (see `dataflow`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from py_trees import composites, decorators
from py_trees.behaviour import Behaviour
from py_trees.common import OneShotPolicy, ParallelPolicy

from vfgrasp_bt.app.recipe.timeout import ClockTimeout
from vfgrasp_bt.core.params import REQUIRED, Param

# How a decorator's outcome relates to its child's, for the data-flow check:
# "succ" / "fail": the keys guaranteed when the child succeeded / failed; "both": when the child
# finished either way; "start": only what was there before it started (the child may have been
# interrupted); "never": the decorator cannot end with this status.
Flow = tuple[str, str]


@dataclass(frozen=True)
class Control:
    tag: str
    kind: str  # "composite" or "decorator"
    doc: str
    params: tuple[Param, ...]
    build: Callable[[str, Mapping[str, Any], list[Behaviour]], Behaviour]
    flow: Flow = ("succ", "fail")
    btcpp: str = ""  # the BehaviorTree.CPP v4 node this maps to, for the XML export

    def param_map(self) -> dict[str, Param]:
        return {p.name: p for p in self.params}


_MEMORY_DOC = ("true: resume at the running child on the next tick; false: re-tick from the first "
               "child every tick (reactive)")


def _memory() -> Param:
    return Param("memory", bool, REQUIRED, doc=_MEMORY_DOC)


def _sequence(name: str, p: Mapping[str, Any], children: list[Behaviour]) -> Behaviour:
    return composites.Sequence(name=name, memory=p["memory"], children=children)


def _selector(name: str, p: Mapping[str, Any], children: list[Behaviour]) -> Behaviour:
    return composites.Selector(name=name, memory=p["memory"], children=children)


def _parallel(name: str, p: Mapping[str, Any], children: list[Behaviour]) -> Behaviour:
    policy: ParallelPolicy.Base
    if p["policy"] == "success_on_all":
        policy = ParallelPolicy.SuccessOnAll(synchronise=p["synchronise"])
    else:
        policy = ParallelPolicy.SuccessOnOne()
    return composites.Parallel(name=name, policy=policy, children=children)


def _simple(cls: type[decorators.Decorator]) -> Callable[[str, Mapping[str, Any], list[Behaviour]], Behaviour]:
    def build(name: str, p: Mapping[str, Any], children: list[Behaviour]) -> Behaviour:
        return cls(name=name, child=children[0])
    return build


def _one_shot(name: str, p: Mapping[str, Any], children: list[Behaviour]) -> Behaviour:
    policy = (OneShotPolicy.ON_COMPLETION if p["on"] == "completion"
              else OneShotPolicy.ON_SUCCESSFUL_COMPLETION)
    return decorators.OneShot(name=name, child=children[0], policy=policy)


CONTROLS: dict[str, Control] = {c.tag: c for c in (
    Control("sequence", "composite", "Tick children in order; fail at the first failure.",
            (_memory(),), _sequence, btcpp="Sequence"),
    Control("selector", "composite", "Tick children in order; succeed at the first success (fallback).",
            (_memory(),), _selector, btcpp="Fallback"),
    Control("parallel", "composite", "Tick every child each tick; the policy decides the outcome.",
            (Param("policy", str, REQUIRED, doc="success_on_all: succeed when every child has; "
                   "success_on_one: succeed when one has (any failure fails)",
                   choices=("success_on_all", "success_on_one")),
             Param("synchronise", bool, True, doc="success_on_all only: do not re-tick children that "
                   "already succeeded")),
            _parallel, btcpp="Parallel"),
    Control("retry", "decorator", "Re-run the child after a failure, up to `attempts` runs in all.",
            (Param("attempts", int, REQUIRED, "1", (1, 1000), "runs in all, the first included"),),
            lambda name, p, ch: decorators.Retry(name=name, child=ch[0], num_failures=p["attempts"]),
            btcpp="RetryUntilSuccessful"),
    Control("timeout", "decorator", "Fail (and stop the child) when it runs longer than a duration "
            "on the cell clock.",
            (Param("duration_s", float, REQUIRED, "s", (0.0, 86400.0), "longest time the child may run"),),
            lambda name, p, ch: ClockTimeout(name=name, child=ch[0], duration_s=p["duration_s"]),
            flow=("succ", "start"), btcpp="Timeout"),
    Control("repeat", "decorator", "Run the child until it has succeeded `count` times; a failure fails.",
            (Param("count", int, REQUIRED, "1", (1, 1_000_000), "successes needed"),),
            lambda name, p, ch: decorators.Repeat(name=name, child=ch[0], num_success=p["count"]),
            btcpp="Repeat"),
    Control("inverter", "decorator", "Swap the child's SUCCESS and FAILURE.", (),
            _simple(decorators.Inverter), flow=("fail", "succ"), btcpp="Inverter"),
    Control("failure_is_success", "decorator", "Report a failed child as SUCCESS.", (),
            _simple(decorators.FailureIsSuccess), flow=("both", "never"), btcpp="ForceSuccess"),
    Control("success_is_failure", "decorator", "Report a successful child as FAILURE.", (),
            _simple(decorators.SuccessIsFailure), flow=("never", "both"), btcpp="ForceFailure"),
    Control("running_is_failure", "decorator", "Report a running child as FAILURE (and stop it).", (),
            _simple(decorators.RunningIsFailure), flow=("succ", "start")),
    Control("running_is_success", "decorator", "Report a running child as SUCCESS.", (),
            _simple(decorators.RunningIsSuccess), flow=("start", "fail")),
    Control("failure_is_running", "decorator", "Report a failed child as RUNNING (keep trying).", (),
            _simple(decorators.FailureIsRunning), flow=("succ", "never")),
    Control("success_is_running", "decorator", "Report a successful child as RUNNING.", (),
            _simple(decorators.SuccessIsRunning), flow=("never", "fail")),
    Control("one_shot", "decorator", "Run the child to completion once; afterwards return that result "
            "without ticking it.",
            (Param("on", str, "success", doc="success: only a success is final (a failure may be "
                   "retried); completion: success or failure is final",
                   choices=("success", "completion")),),
            _one_shot, btcpp="RunOnce"),
)}

RESERVED_PARAMS = ("name",)  # accepted on every node: overrides the node's path segment
INCLUDE = "include"


def control(tag: str) -> Control | None:
    return CONTROLS.get(tag)

