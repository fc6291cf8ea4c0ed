"""run_summary: stage records, the closing text, the ground-truth check and node names for people."""

from __future__ import annotations

from pathlib import Path

from py_trees.common import Status

from vfgrasp_bt.app.run_summary import (
    StageRecord,
    fmt,
    is_short,
    readable_name,
    short_name,
    summary_text,
    truth_disagrees,
)


def test_a_stage_record_counts_runs_and_keeps_the_first_start_and_the_end():
    st = StageRecord("sequence[1]/squeeze", "squeeze")
    st.observe(Status.INVALID, 0.0, "")
    assert (st.status, st.runs) == ("not run", 0)
    st.observe(Status.RUNNING, 1.0, "squeezing")
    st.observe(Status.RUNNING, 1.5, "squeezing")
    assert (st.status, st.runs, st.first_running_s, st.ended_s) == ("running", 1, 1.0, None)
    st.observe(Status.FAILURE, 2.0, "travel limit")
    assert (st.status, st.ended_s, st.message) == ("failure", 2.0, "travel limit")
    st.observe(Status.FAILURE, 2.5, "later")  # still the same end
    assert (st.ended_s, st.message) == (2.0, "travel limit")
    st.observe(Status.RUNNING, 3.0, "")  # retried
    st.observe(Status.SUCCESS, 4.0, "ifg3")
    assert (st.status, st.runs, st.first_running_s, st.ended_s, st.message) == ("success", 2, 1.0, 4.0, "ifg3")


def test_a_stage_that_starts_and_ends_within_one_tick_counts_one_run():
    st = StageRecord("release", "release")
    st.observe(Status.SUCCESS, 0.5, "opened")
    assert (st.status, st.runs, st.first_running_s, st.ended_s) == ("success", 1, 0.5, 0.5)


def test_summary_text_lists_the_stages_that_ran_and_the_ground_truth():
    summary = {
        "recipe": "sausage", "cell": "sim", "outcome": "success", "failure_reason": "",
        "cell_time_s": 12.345, "wall_time_s": 3.0, "ticks": 370,
        "stages": [
            {"path": "sequence[1]/retry/sequence[0]/squeeze", "status": "success", "first_running_s": 1.0,
             "ended_s": 3.5, "runs": 2},
            {"path": "sequence[2]/place", "status": "not run", "first_running_s": None, "ended_s": None, "runs": 0},
        ],
        "ground_truth": {"lifted": True, "dropped": True, "peak_pad_force_n": 1.23456},
        "ground_truth_disagrees": ["dropped"],
    }
    assert summary_text(summary, Path("runs/x")).splitlines() == [
        "== sausage on sim: SUCCESS",
        "   cell time 12.35 s, wall 3.00 s, 370 ticks",
        "    success  retry/squeeze  2.50 s  x2",
        "   ground truth: lifted=True, dropped=True, peak_pad_force_n=1.23",
        "   WARNING: the tree succeeded but ground truth says dropped (the behaviours cannot see ground truth)",
        "   run folder: runs/x",
    ]


def test_a_success_that_ground_truth_contradicts_is_flagged():
    assert truth_disagrees("success", {"dropped": True, "damaged": True, "placed": False}) == ["dropped", "damaged"]
    assert truth_disagrees("success", {"lifted": False, "placed": False, "dropped": False}) == [], \
        "a probe that never lifts is not judged on lifted / placed"
    assert truth_disagrees("failure", {"dropped": True}) == []
    assert truth_disagrees("success", None) == []
    assert truth_disagrees("success", {"placed": False, "dropped": False}, placed=True) == ["not placed"]


def test_node_names_for_people():
    path = "sequence[1]/retry/sequence[0]/grasp/sequence[1]/close_until_contact"
    assert readable_name(path) == "retry/grasp/close_until_contact"
    assert readable_name("selector/lift[2]") == "lift"
    assert short_name("a/sequence[1]/squeeze[3]") == "squeeze" and short_name("wait") == "wait"


def test_values_on_a_progress_line():
    assert fmt(0.123456) == "0.123" and fmt({"left": 1.23456, "right": "x"}) == "{left: 1.23, right: x}"
    assert fmt(3) == "3"
    assert is_short(1.5) and is_short("ifg3") and not is_short("x" * 40) and not is_short([1, 2])
