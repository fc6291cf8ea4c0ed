"""Arm paths for `lift`: a straight lift, or one of the disturbance presets of `vfgrasp_bt.core.lift_paths`
(the paper's predefined path after the grasp: fast accelerations, a shake)."""

from __future__ import annotations

from typing import Any

from behaviours.base import Param
from vfgrasp_bt.core.lift_paths import Waypoint, lift_path
from vfgrasp_bt.core.types import Pose

PATH_PARAMS: tuple[Param, ...] = (
    Param("to", Pose, None, doc="where the path ends {x_mm, y_mm, z_mm, r_deg} (unset: straight above "
                                "the grasp by lift_mm)"),
    Param("lift_mm", float, 50.0, "mm", (1.0, 400.0), "straight lift before any disturbance"),
    Param("lift_off_mm", float, 0.0, "mm", (0.0, 100.0),
          "the first mm of the lift go slowly (0: no slow start): an item that slips at lift-off then "
          "slides at the lift-off speed while still on the table, so the drop guard sees it and "
          "tightens before it is carried, instead of after it has fallen"),
    Param("lift_off_speed_mm_s", float, 5.0, "mm/s", (1.0, 1000.0), "speed of the slow start"),
    Param("disturbance", str, "none", doc="none: one move; fast: at the top speed and acceleration; "
          "shake: lift, quick strokes, on; paper: fast lift, sideways and vertical shakes, on",
          choices=("none", "fast", "shake", "paper")),
    Param("speed_mm_s", float, 100.0, "mm/s", (1.0, 1000.0), "speed of the ordinary legs"),
    Param("accel_mm_s2", float, 1000.0, "mm/s^2", (1.0, 20000.0), "acceleration of the ordinary legs"),
    Param("max_speed_mm_s", float, 300.0, "mm/s", (1.0, 1000.0), "speed of the disturbing legs"),
    Param("max_accel_mm_s2", float, 10000.0, "mm/s^2", (1.0, 20000.0), "acceleration of the disturbing legs"),
    Param("amplitude_mm", float, 15.0, "mm", (1.0, 100.0), "shake stroke"),
    Param("cycles", int, 2, "1", (1, 20), "shake strokes back and forth"),
    Param("axis", str, "y", doc="shake direction", choices=("x", "y", "z")),
    Param("timeout_s", float, 30.0, "s", (0.1, 600.0), "fail when the path is not done by then"),
)


def plan_path(p: Any, start: Pose) -> list[Waypoint]:
    """The waypoints from the grasp pose `start` along the path the parameters describe."""
    up = start.offset(dz_mm=p.lift_mm)
    to = p.to if p.to is not None else up
    disturbance = None if p.disturbance == "none" else p.disturbance
    legs = lift_path(start, to, disturbance, speed_mm_s=p.speed_mm_s, accel_mm_s2=p.accel_mm_s2,
                     max_speed_mm_s=p.max_speed_mm_s, max_accel_mm_s2=p.max_accel_mm_s2,
                     amplitude_mm=p.amplitude_mm, cycles=p.cycles, axis=p.axis, lift_mm=p.lift_mm)
    if disturbance is None and p.to is not None:
        # lift clear of the table first, then across
        legs = [Waypoint(up, p.speed_mm_s, p.accel_mm_s2), *legs]
    if p.lift_off_mm > 0:
        off = start.offset(dz_mm=min(p.lift_off_mm, p.lift_mm))
        legs = [Waypoint(off, min(p.lift_off_speed_mm_s, p.speed_mm_s), p.accel_mm_s2), *legs]
    return legs
