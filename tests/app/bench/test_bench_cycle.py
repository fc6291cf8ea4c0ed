"""bench cycle: the per-cycle timeline from the stages' marks, the runner's own timing preferred when its
summary has it, the report's figures; and one short run on the hardware path (no timed assertion)."""

from __future__ import annotations

import json

import pytest

from vfgrasp_bt.app.bench import cycle as C


def test_the_timeline_splits_a_cycle_into_its_steps():
    t = C.Timeline()
    t.cycle_start(1.000)
    t.step("read", 1.000, 1.002)
    t.step("perceive", 1.002, 1.005)
    t.step("tick", t.mark, 1.006)
    t.step("act", 1.006, 1.0065)
    t.cycle_start(1.010)
    t.step("read", 1.010, 1.011)
    t.run_end(1.012)
    assert [round(x, 3) for x in t.steps["total"]] == [10.0, 2.0]
    assert [round(x, 3) for x in t.steps["read"]] == [2.0, 1.0]
    assert [round(x, 3) for x in t.steps["tick"]] == [1.0]
    assert t.start is None and t.mark is None


def test_timed_parts_are_kept_by_name():
    t = C.Timeline()
    assert t.timed(lambda x: x + 1, "perceive.hand")(1) == 2
    with pytest.raises(ValueError):
        t.timed(lambda: int("x"), "read.hand")()
    assert set(t.parts) == {"perceive.hand", "read.hand"}


def test_stats_take_the_percentiles_of_the_values():
    assert C.stats(list(map(float, range(1, 101)))) == {"p50": 50.0, "p95": 95.0, "max": 100.0}
    assert C.stats([]) == {"p50": None, "p95": None, "max": None}


def test_the_runners_cycle_timing_is_taken_when_every_summary_has_it():
    a = {"cycle_timing": {"series_ms": {s: [1.0, 2.0] for s in C.STEPS}}}
    b = {"cycle_timing": {"series_ms": {s: [3.0] for s in C.STEPS}}}
    assert C.from_summaries([a, b]) == {s: [1.0, 2.0, 3.0] for s in C.STEPS}
    assert C.from_summaries([a, {}]) is None


def test_the_baseline_tree_runs_for_its_cycles():
    from py_trees.common import Status

    tree = C.Cycles(3)
    assert [tree.tick_once() or tree.status for _ in range(3)] == [Status.RUNNING, Status.RUNNING, Status.SUCCESS]


def test_the_report_counts_overruns_against_the_period_and_judges_the_target():
    timed, base = C.Timeline(), C.Timeline()
    for s in C.STEPS:
        timed.steps[s] = [4.0] * 99 + [12.0]
        base.steps[s] = [2.0] * 100
    runs = [{"outcome": "success", "reason": "", "cycles": 100, "hand_retries": 0}]
    r = C.report(timed.steps, base, timed, runs, {"frames": 100}, "bench")
    assert (r["cycles"], r["overruns"], r["baseline"]["overruns"]) == (100, 1, 0)
    assert r["steps_ms"]["total"] == {"p50": 4.0, "p95": 4.0, "max": 12.0}
    assert r["ratio_p95_to_baseline"]["total"] == 2.0
    assert r["target"]["ok"] is False  # one overrun
    assert "MISS whole cycle p95 4.00 ms <= 5.56 ms" in C.format_report(r)


def test_the_report_says_which_running_stage_each_overrun_fell_in():
    timed, base = C.Timeline(), C.Timeline()
    for s in C.STEPS:
        timed.steps[s] = [4.0] * 8 + [12.0, 30.0]
        base.steps[s] = [2.0] * 10
    timed.cycle_stage = ["wait_for_object"] * 2 + ["squeeze"] * 6 + ["squeeze", "wait_for_object"]
    runs = [{"outcome": "success", "reason": "", "cycles": 10, "hand_retries": 0}]
    r = C.report(timed.steps, base, timed, runs, {"frames": 10}, "bench")
    assert r["overruns_by_stage"] == {"squeeze": 1, "wait_for_object": 1}
    assert "by running stage: squeeze 1, wait_for_object 1" in C.format_report(r)


@pytest.mark.sim
@pytest.mark.slow
def test_a_short_run_on_the_hardware_path(tmp_path, capsys):
    code = C.main(["--cycles", "30", "--json", "--recording", str(tmp_path / "squeeze.db3")])
    r = json.loads(capsys.readouterr().out)
    assert code in (0, 2)
    assert r["recording"]["frames"] > 100 and r["recording"]["outcome"] == "success"
    assert r["runs"][0]["outcome"] == "success" and r["cycles"] >= 30
    assert r["baseline"]["cycles"] == r["cycles"]
    assert {"capture_background", "close_until_contact", "squeeze"} <= set(r["tick_by_stage_ms"])
    assert {"perceive.hand", "perceive.object", "read.camera", "read.hand"} <= set(r["parts_ms"])
