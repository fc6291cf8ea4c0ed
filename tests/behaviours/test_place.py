"""`place`: above the place pose, then down; clear failures."""

from __future__ import annotations

from py_trees.common import Status

from behaviours.place import Place
from vfgrasp_bt.types import Pose

from .conftest import make_bench

TO = {"x_mm": 250, "y_mm": 60, "z_mm": 30}


def test_approaches_from_above_then_lowers():
    place = Place(name="place", to=TO, above_mm=40, speed_mm_s=200, lower_speed_mm_s=50, watch=False)
    bench = make_bench([place])
    assert bench.run(300) == Status.SUCCESS
    moves = [(p, v) for _, p, v in bench.rig.arm.moves]
    assert moves == [(Pose(250, 60, 70, 0), 200.0), (Pose(250, 60, 30, 0), 50.0)]
    assert bench.rig.arm.pose() == Pose(250, 60, 30, 0)
    assert bench.events("placed")


def test_times_out():
    place = Place(name="place", to=TO, speed_mm_s=1.0, timeout_s=0.5, watch=False)
    bench = make_bench([place])
    assert bench.run(300) == Status.FAILURE
    assert place.feedback_message == "not placed within 0.5 s"
    assert bench.rig.arm.motion is None, "the running move is cancelled"
