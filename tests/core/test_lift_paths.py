"""Lift path presets stay within the limits and shake where asked."""

from __future__ import annotations

import pytest

from vfgrasp_bt.core.lift_paths import Waypoint, lift_path, peak_accel_mm_s2, plan_lift
from vfgrasp_bt.core.types import Pose

START, TO = Pose(300, 0, 20, 0), Pose(300, 0, 120, 0)


def test_plain_lift_is_one_clamped_move():
    path = lift_path(START, TO, None, speed_mm_s=900, accel_mm_s2=500, max_speed_mm_s=300)
    assert path == [Waypoint(TO, 300, 500)]


def test_fast_uses_the_limits():
    path = lift_path(START, TO, "fast", max_speed_mm_s=400, max_accel_mm_s2=15000)
    assert path == [Waypoint(TO, 400, 15000)]


def test_shake_goes_up_then_strokes_then_on():
    path = lift_path(START, TO, "shake", amplitude_mm=10, cycles=3, axis="x", lift_mm=40,
                     max_accel_mm_s2=8000)
    assert path[0].pose == START.offset(dz_mm=40)
    strokes = [w.pose.x_mm - 300 for w in path[1:-2]]
    assert strokes == [10, -10] * 3
    assert path[-2].pose == START.offset(dz_mm=40) and path[-1].pose == TO
    assert peak_accel_mm_s2(path) == 8000


def test_paper_path_has_sideways_and_vertical_shakes_within_limits():
    path = lift_path(START, TO, "paper", amplitude_mm=15, cycles=2, lift_mm=50,
                     max_speed_mm_s=250, max_accel_mm_s2=12000)
    assert all(w.speed_mm_s <= 250 and w.accel_mm_s2 <= 12000 for w in path)
    ys = {w.pose.y_mm for w in path}
    zs = {w.pose.z_mm for w in path}
    assert {15, -15} <= ys and {85, 55} <= zs      # vertical shake of +-15 around z = 70
    assert min(zs) > START.z_mm and path[-1].pose == TO


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="unknown disturbance 'wobble'"):
        lift_path(START, TO, "wobble")
    with pytest.raises(ValueError, match="speed_mm_s must be positive, got 0"):
        lift_path(START, TO, None, speed_mm_s=0)
    with pytest.raises(ValueError, match="shake axis must be one of x, y, z, got 'q'"):
        lift_path(START, TO, "shake", axis="q")


PLAN = {"lift_mm": 50.0, "lift_off_mm": 0.0, "lift_off_speed_mm_s": 5.0, "speed_mm_s": 100.0, "accel_mm_s2": 1000.0,
        "max_speed_mm_s": 300.0, "max_accel_mm_s2": 10000.0, "amplitude_mm": 15.0, "cycles": 2, "axis": "y"}


def test_plan_without_a_target_lifts_straight_up_by_lift_mm():
    assert plan_lift(START, None, None, **PLAN) == [Waypoint(START.offset(dz_mm=50), 100, 1000)]


def test_plan_across_lifts_clear_of_the_table_first():
    across = Pose(250, 60, 80, 0)
    assert plan_lift(START, across, None, **PLAN) == [Waypoint(START.offset(dz_mm=50), 100, 1000),
                                                      Waypoint(across, 100, 1000)]


def test_plan_with_a_slow_lift_off_starts_slowly_never_above_the_lift():
    path = plan_lift(START, None, "shake", **{**PLAN, "lift_off_mm": 10.0, "lift_off_speed_mm_s": 5.0})
    assert path[0] == Waypoint(START.offset(dz_mm=10), 5, 1000)
    assert path[1:] == lift_path(START, START.offset(dz_mm=50), "shake", amplitude_mm=15, cycles=2, axis="y",
                                 lift_mm=50)
    high = plan_lift(START, None, None, **{**PLAN, "lift_off_mm": 80.0, "lift_off_speed_mm_s": 500.0})
    assert high[0] == Waypoint(START.offset(dz_mm=50), 100, 1000), "capped at lift_mm and speed_mm_s"
