"""Arm paths shared by `lift` and `place`: a straight lift, then waypoints or a named preset."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from vfgrasp_bt.types import Pose

from .base import Param


@dataclass(frozen=True)
class Waypoint:
    pose: Pose
    speed_mm_s: float
    accel_mm_s2: float = 0.0  # 0: the arm's default
    label: str = ""


PATH_PARAMS: tuple[Param, ...] = (
    Param("lift_mm", float, 40.0, "mm", (0.0, 400.0), "first a straight lift by this much"),
    Param("to", list[Pose], (), doc="then these waypoints {x_mm, y_mm, z_mm, r_deg}, in order"),
    Param("speed_mm_s", float, 120.0, "mm/s", (1.0, 1000.0), "linear speed of every leg"),
    Param("accel_mm_s2", float, 0.0, "mm/s^2", (0.0, 20000.0), "acceleration (0: the arm's default)"),
    Param("timeout_s", float, 30.0, "s", (0.1, 600.0), "fail when the path is not done by then"),
)


def plan_path(p: Any, start: Pose) -> list[Waypoint]:
    """The legs of a path from the present pose: the lift, then the waypoints."""
    legs = []
    if p.lift_mm > 0:
        legs.append(Waypoint(start.offset(dz_mm=p.lift_mm), p.speed_mm_s, p.accel_mm_s2, "lift"))
    legs += [Waypoint(w, p.speed_mm_s, p.accel_mm_s2, f"waypoint {i + 1}") for i, w in enumerate(p.to)]
    return legs
