"""Straight-line arm motion with trapezoidal speed profiles, in the MG400's four axes.

A `Segment` gives the pose (x, y, z mm, r deg) and velocity at a time since its start. Linear
axes share one straight line; r follows the same normalised profile. `Brake` decelerates from
the present velocity at the arm's maximum acceleration (what `stop()` does).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ArmLimits:
    """MG400-like limits (the vendor quotes joint speeds of 300 deg/s; TCP figures here are the
    stand-in's, chosen so the paper's fast lift disturbances are reachable) [unverified]."""

    max_speed_mm_s: float = 500.0
    max_accel_mm_s2: float = 20000.0
    default_accel_mm_s2: float = 2000.0
    max_r_speed_deg_s: float = 300.0
    max_r_accel_deg_s2: float = 3000.0
    reach_min_mm: float = 120.0
    reach_max_mm: float = 440.0
    z_min_mm: float = -5.0
    z_max_mm: float = 250.0


def _trapezoid_time(distance: float, speed: float, accel: float) -> tuple[float, float, float]:
    """(accel time, cruise time, peak speed) for a rest-to-rest move."""
    if distance <= 0.0:
        return 0.0, 0.0, 0.0
    t_acc = speed / accel
    if accel * t_acc * t_acc >= distance:      # triangle: never reaches `speed`
        t_acc = math.sqrt(distance / accel)
        return t_acc, 0.0, accel * t_acc
    return t_acc, (distance - accel * t_acc * t_acc) / speed, speed


@dataclass(frozen=True)
class Segment:
    start: np.ndarray          # (4,) x, y, z mm, r deg
    goal: np.ndarray
    t_acc_s: float
    t_cruise_s: float

    @classmethod
    def plan(cls, start: np.ndarray, goal: np.ndarray, speed_mm_s: float, accel_mm_s2: float,
             limits: ArmLimits) -> Segment:
        delta = goal - start
        lin = float(np.linalg.norm(delta[:3]))
        rot = abs(float(delta[3]))
        ta, tc, _ = _trapezoid_time(lin, speed_mm_s, accel_mm_s2)
        ra, rc, _ = _trapezoid_time(rot, limits.max_r_speed_deg_s, limits.max_r_accel_deg_s2)
        if 2 * ra + rc > 2 * ta + tc:             # rotation dominates: stretch its profile
            ta, tc = ra, rc
        return cls(start.astype(float), goal.astype(float), ta, tc)

    @property
    def duration_s(self) -> float:
        return 2 * self.t_acc_s + self.t_cruise_s

    def _fraction(self, t: float) -> tuple[float, float]:
        """Normalised progress s in [0, 1] and ds/dt at time t."""
        ta, tc, total = self.t_acc_s, self.t_cruise_s, self.duration_s
        if total <= 0.0 or t >= total:
            return 1.0, 0.0
        t = max(t, 0.0)
        peak = 1.0 / (ta + tc)                     # area under the normalised profile is 1
        acc = peak / ta if ta > 0 else 0.0
        if t < ta:
            return 0.5 * acc * t * t, acc * t
        if t < ta + tc:
            return 0.5 * acc * ta * ta + peak * (t - ta), peak
        rem = total - t
        return 1.0 - 0.5 * acc * rem * rem, acc * rem

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        s, ds = self._fraction(t)
        delta = self.goal - self.start
        return self.start + s * delta, ds * delta


@dataclass(frozen=True)
class Brake:
    """Constant deceleration from `velocity` (per axis) to rest."""

    start: np.ndarray
    velocity: np.ndarray
    accel_mm_s2: float
    r_accel_deg_s2: float

    @property
    def duration_s(self) -> float:
        lin = float(np.linalg.norm(self.velocity[:3])) / self.accel_mm_s2
        rot = abs(float(self.velocity[3])) / self.r_accel_deg_s2
        return max(lin, rot)

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        total = self.duration_s
        if total <= 0.0:
            return self.start.copy(), np.zeros(4)
        t = min(max(t, 0.0), total)
        decel = self.velocity / total
        return self.start + self.velocity * t - 0.5 * decel * t * t, self.velocity - decel * t
