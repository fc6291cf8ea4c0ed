"""cycle_timing: steps from the instants of a cycle, the camera period, the summary's shape."""

from __future__ import annotations

import py_trees
import pytest

from vfgrasp_bt.app.cycle_timing import STEPS, CycleTimes, StepVisitor, TimedCamera


def test_steps_sum_to_the_total_and_the_summary_shape():
    c = CycleTimes()
    # instants (ns): arrived, sensed, perceived, ticked, acted; frames 1/30 s apart
    out = c.add(0, 1_000_000, 3_000_000, 3_500_000, 3_600_000, 0.0)
    assert out == {"read": 1.0, "perceive": 2.0, "tick": 0.5, "act": 0.1, "total": pytest.approx(3.6)}
    c.add(0, 2_000_000, 40_000_000, 41_000_000, 41_000_000, 1 / 30)
    c.add(0, 1_000_000, 2_000_000, 3_000_000, 4_000_000, 2 / 30)
    s = c.summary()
    assert s["period_ms"] == pytest.approx(1000 / 30) and s["cycles"] == 3 and s["overruns"] == 1
    assert set(s["steps_ms"]) == set(STEPS) == set(s["series_ms"])
    assert s["steps_ms"]["perceive"] == {"p50": 2.0, "p95": pytest.approx(34.4), "max": 38.0}
    assert s["series_ms"]["total"] == [pytest.approx(3.6), 41.0, 4.0]


def test_no_cycles_and_a_single_frame():
    s = CycleTimes().summary()
    assert s["cycles"] == 0 and s["period_ms"] == 0.0 and s["overruns"] == 0
    assert s["steps_ms"]["total"] == {"p50": 0.0, "p95": 0.0, "max": 0.0}


def test_the_camera_and_the_visitor_note_their_instants():
    clock = iter(range(100, 200))

    class Cam:
        intrinsics = "I"

        def read(self, timeout_s):
            return "frame"

    cam = TimedCamera(Cam(), lambda: next(clock))
    assert cam.read(1.0) == "frame" and cam.arrived_ns == 100 and cam.intrinsics == "I"
    sense, perceive = py_trees.behaviours.Success("sense"), py_trees.behaviours.Success("perceive")
    root = py_trees.composites.Sequence("root", memory=False, children=[sense, perceive])
    bt = py_trees.trees.BehaviourTree(root)
    v = StepVisitor(sense, perceive, lambda: next(clock))
    bt.add_visitor(v)
    bt.tick()
    assert (v.sensed_ns, v.perceived_ns) == (101, 102)
