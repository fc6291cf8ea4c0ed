"""Lift guards: drop (object-to-fingers distance change) and rotation (principal-axis angle change,
unwrapped across 180 deg). Each re-baselines after a detection so detection goes on."""

from __future__ import annotations

import math
from dataclasses import dataclass

from vfgrasp_bt.core.perception.geometry import axis_angle_diff_deg, orientation_pca
from vfgrasp_bt.core.perception.pipeline import Observation


@dataclass(frozen=True)
class GuardReading:
    """The change since the baseline (px or deg; None when not measurable), whether it exceeded the
    threshold, and whether the object or the fingers were not seen (`lost`, also `detected`)."""

    value: float | None
    detected: bool
    lost: bool = False


def finger_object_distance_px(obs: Observation) -> float | None:
    """Distance from the object centroid to the mean centroid of the fingers."""
    mid = obs.hand.mean_centroid_px
    if mid is None or obs.obj is None:
        return None
    return math.hypot(obs.obj.centroid_px[0] - mid[0], obs.obj.centroid_px[1] - mid[1])


class DropGuard:
    """d_diff = d(t) - d(0); |d_diff| over the threshold: sliding or dropping, then d(0) := d(t)."""

    def __init__(self, threshold_px: float):
        self.threshold_px = threshold_px
        self.baseline_px: float | None = None

    def start(self, obs: Observation) -> None:
        self.baseline_px = finger_object_distance_px(obs)
        if self.baseline_px is None:
            raise ValueError("the drop guard needs the object and both fingers at its start")

    def update(self, obs: Observation) -> GuardReading:
        if self.baseline_px is None:
            raise RuntimeError("DropGuard.update before start")
        d = finger_object_distance_px(obs)
        if d is None:
            return GuardReading(None, True, lost=True)
        diff = d - self.baseline_px
        detected = abs(diff) > self.threshold_px
        if detected:
            self.baseline_px = d
        return GuardReading(diff, detected)


def object_angle_deg(obs: Observation, method: str) -> float | None:
    if obs.obj is None:
        return None
    return obs.obj.orientation_deg if method == "moments" else orientation_pca(obs.obj.contour)


class RotationGuard:
    """theta_diff = theta(t) - theta(0) of the object's principal axis, unwrapped into (-90, 90];
    over the threshold: sliding while rotating, then theta(0) := theta(t).

    method "moments" (default) reads the axis from the region's second-order moments; "pca" from
    the contour points as in the paper (biased by uneven contour sampling)."""

    METHODS = ("moments", "pca")

    def __init__(self, threshold_deg: float, method: str = "moments"):
        if method not in self.METHODS:
            raise ValueError(f"unknown orientation method '{method}' (expected moments or pca)")
        self.threshold_deg = threshold_deg
        self.method = method
        self.baseline_deg: float | None = None

    def start(self, obs: Observation) -> None:
        self.baseline_deg = object_angle_deg(obs, self.method)
        if self.baseline_deg is None:
            raise ValueError("the rotation guard needs the object at its start")

    def update(self, obs: Observation) -> GuardReading:
        if self.baseline_deg is None:
            raise RuntimeError("RotationGuard.update before start")
        theta = object_angle_deg(obs, self.method)
        if theta is None:
            return GuardReading(None, True, lost=True)
        diff = axis_angle_diff_deg(theta, self.baseline_deg)
        detected = abs(diff) > self.threshold_deg
        if detected:
            self.baseline_deg = theta
        return GuardReading(diff, detected)
