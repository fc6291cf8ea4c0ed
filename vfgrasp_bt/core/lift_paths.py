"""Lift path presets: pure functions expanding a lift into arm waypoints, for any cell.

`lift_path(start, to, disturbance)` gives the waypoints of a path, and `plan_lift` the whole lift
(a slow lift-off, clear of the table before going across) that the lift behaviour sends one after
the other (`Arm.move_to(w.pose, w.speed_mm_s, w.accel_mm_s2)`). Disturbances imitate the paper's
predefined path after the grasp:

- None: one straight move at the given speed and acceleration;
- "fast": the same move at the fastest speed and acceleration allowed;
- "shake": lift, then `cycles` quick back-and-forth strokes of `amplitude_mm` along `axis` at the
  fastest allowed acceleration, then on to the target;
- "paper": the predefined path: a fast lift, a shake sideways, a shake up and down, then to `to`.

Every waypoint respects `max_speed_mm_s` and `max_accel_mm_s2`.
"""

from __future__ import annotations

from dataclasses import dataclass

from vfgrasp_bt.core.types import Pose

DISTURBANCES = ("fast", "shake", "paper")
AXES = ("x", "y", "z")


@dataclass(frozen=True)
class Waypoint:
    pose: Pose
    speed_mm_s: float
    accel_mm_s2: float


def _check(name: str, value: float) -> None:
    if not value > 0:
        raise ValueError(f"{name} must be positive, got {value:g}")


def _shake(centre: Pose, axis: str, amplitude_mm: float, cycles: int, speed_mm_s: float,
           accel_mm_s2: float) -> list[Waypoint]:
    if axis not in AXES:
        raise ValueError(f"shake axis must be one of {', '.join(AXES)}, got '{axis}'")
    if cycles < 1:
        raise ValueError(f"shake cycles must be at least 1, got {cycles}")
    _check("shake amplitude_mm", amplitude_mm)
    d = {"x": "dx_mm", "y": "dy_mm", "z": "dz_mm"}[axis]
    out = []
    for _ in range(cycles):
        out.append(Waypoint(centre.offset(**{d: amplitude_mm}), speed_mm_s, accel_mm_s2))
        out.append(Waypoint(centre.offset(**{d: -amplitude_mm}), speed_mm_s, accel_mm_s2))
    out.append(Waypoint(centre, speed_mm_s, accel_mm_s2))
    return out


def lift_path(start: Pose, to: Pose, disturbance: str | None = None, *, speed_mm_s: float = 100.0,
              accel_mm_s2: float = 1000.0, max_speed_mm_s: float = 300.0,
              max_accel_mm_s2: float = 10000.0, amplitude_mm: float = 15.0, cycles: int = 2,
              axis: str = "y", lift_mm: float = 50.0) -> list[Waypoint]:
    """Waypoints from `start` (the grasp pose) to `to`, with an optional disturbance.

    `lift_mm` is how far straight up the item goes before a shake (the shake happens clear of the
    table); the speed and acceleration arguments are clamped to the maxima.
    """
    for name, value in (("speed_mm_s", speed_mm_s), ("accel_mm_s2", accel_mm_s2),
                        ("max_speed_mm_s", max_speed_mm_s), ("max_accel_mm_s2", max_accel_mm_s2)):
        _check(name, value)
    speed = min(speed_mm_s, max_speed_mm_s)
    accel = min(accel_mm_s2, max_accel_mm_s2)
    if disturbance is None:
        return [Waypoint(to, speed, accel)]
    if disturbance not in DISTURBANCES:
        raise ValueError(f"unknown disturbance '{disturbance}' (choose from {', '.join(DISTURBANCES)})")
    fast_speed, fast_accel = max_speed_mm_s, max_accel_mm_s2
    if disturbance == "fast":
        return [Waypoint(to, fast_speed, fast_accel)]
    _check("lift_mm", lift_mm)
    up = start.offset(dz_mm=lift_mm)
    if disturbance == "shake":
        return [Waypoint(up, speed, accel),
                *_shake(up, axis, amplitude_mm, cycles, fast_speed, fast_accel),
                Waypoint(to, speed, accel)]
    # "paper": fast lift, sideways shake, vertical shake, then to the target
    return [Waypoint(up, fast_speed, fast_accel),
            *_shake(up, axis, amplitude_mm, cycles, fast_speed, fast_accel),
            *_shake(up, "z", min(amplitude_mm, lift_mm / 2), cycles, fast_speed, fast_accel),
            Waypoint(to, speed, accel)]


def plan_lift(start: Pose, to: Pose | None, disturbance: str | None, *, lift_mm: float, lift_off_mm: float,
              lift_off_speed_mm_s: float, speed_mm_s: float, accel_mm_s2: float, max_speed_mm_s: float,
              max_accel_mm_s2: float, amplitude_mm: float, cycles: int, axis: str) -> list[Waypoint]:
    """The lift's waypoints from the grasp pose `start` to `to` (None: straight above `start` by
    `lift_mm`) along `lift_path`. A plain move across first lifts clear of the table by `lift_mm`;
    with `lift_off_mm` the first millimetres go at `lift_off_speed_mm_s` (no faster than
    `speed_mm_s`): an item that slips at lift-off then slides slowly while still on the table, where
    a guard can catch it before it is carried."""
    up = start.offset(dz_mm=lift_mm)
    legs = lift_path(start, to if to is not None else up, disturbance, speed_mm_s=speed_mm_s,
                     accel_mm_s2=accel_mm_s2, max_speed_mm_s=max_speed_mm_s, max_accel_mm_s2=max_accel_mm_s2,
                     amplitude_mm=amplitude_mm, cycles=cycles, axis=axis, lift_mm=lift_mm)
    if disturbance is None and to is not None:
        legs = [Waypoint(up, speed_mm_s, accel_mm_s2), *legs]
    if lift_off_mm > 0:
        off = start.offset(dz_mm=min(lift_off_mm, lift_mm))
        legs = [Waypoint(off, min(lift_off_speed_mm_s, speed_mm_s), accel_mm_s2), *legs]
    return legs


def peak_accel_mm_s2(path: list[Waypoint]) -> float:
    """The largest acceleration any waypoint asks for."""
    return max((w.accel_mm_s2 for w in path), default=0.0)
