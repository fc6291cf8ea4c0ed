"""Where the item is against the hand, from its depth points: its top's height in the hand frame
and how far it rose while lifted (an item the fingers slid up over never rises), and its offset
from the fingers along the closing axis and across the pads (to re-centre a regrasp on it).

The hand frame is the one of `vfgrasp_bt.core.camera_mount` (x along the closing axis, y across
the fingers, z up towards the palm); it turns with the arm's r.
"""

from __future__ import annotations

import math

import numpy as np

from vfgrasp_bt.core.camera_mount import CameraInHand
from vfgrasp_bt.core.perception.geometry import object_depth_pixels, sample_depth_m, top_cap_mm
from vfgrasp_bt.core.perception.segmentation import ObjectObservation
from vfgrasp_bt.core.types import Frame, Pose

MIN_POINTS = 10  # fewer depth points on the item: too few to place it


def item_top_mm(frame: Frame, obj: ObjectObservation, mount: CameraInHand) -> float | None:
    """The height (hand z, mm) of the item's top: the 95th percentile of its depth points in the
    hand frame (robust to a stray point); None with too little depth."""
    uv, z = object_depth_pixels(frame, obj)
    if len(z) < MIN_POINTS:
        return None
    return float(np.quantile(mount.pixels_to_hand_mm(frame.intrinsics, uv, z)[:, 2], 0.95))


class RiseTracker:
    """How far the item's top rose in the world (arm height plus its top in the hand frame) since
    the first reading: `update` gives the largest rise so far (mm)."""

    def __init__(self) -> None:
        self.top0_mm: float | None = None
        self.rise_mm = 0.0

    def update(self, arm_z_mm: float, top_in_hand_mm: float) -> float:
        world_top = float(arm_z_mm) + top_in_hand_mm
        if self.top0_mm is None:
            self.top0_mm = world_top
        self.rise_mm = max(self.rise_mm, world_top - self.top0_mm)
        return self.rise_mm


def across_centre_mm(frame: Frame, obj: ObjectObservation, mount: CameraInHand, cap_share: float) -> float | None:
    """The item's centre across the fingers (hand y, mm; 0 = on the pads' centre line): the middle
    of the y extent (2nd-98th percentile) of its top cap, the depth points in the top `cap_share`
    of its height. An oblique camera sees the near side down to the table but the far side only
    above its grazing line, so the whole region's extent (or mean) is pulled towards the camera;
    the top cap is seen whole. None with too little depth."""
    found = top_cap_mm(frame, obj, mount, cap_share, min_points=MIN_POINTS)
    if found is None:
        return None
    low, high = np.percentile(found[0][:, 1], [2.0, 98.0])
    return float((low + high) / 2.0)


def along_mm(frame: Frame, obj: ObjectObservation, offset_px: float) -> float:
    """An offset along image x (px) at the item's median depth -> millimetres (0 without depth)."""
    ys, xs = np.nonzero(obj.mask)
    if len(xs) == 0:
        return 0.0
    uv = np.column_stack([xs + obj.roi[0], ys + obj.roi[1]])
    z, valid = sample_depth_m(frame, uv)
    if not valid.any():
        return 0.0
    return offset_px * float(np.median(z[valid])) / frame.intrinsics.fx * 1000.0


def correction_mm(offset_mm: float, max_mm: float, min_mm: float) -> float:
    """An approach correction: the offset clamped to +-`max_mm`, 0 when smaller than `min_mm`."""
    shift = max(-max_mm, min(max_mm, offset_mm))
    return 0.0 if abs(shift) < min_mm else shift


def shifted_pose(pose: Pose, along_mm: float, across_mm: float) -> Pose:
    """`pose` moved by a hand-frame offset: image x runs along the hand's closing axis (the left
    finger on the left), hand y across the fingers, and the hand frame turns with the arm's r."""
    r = math.radians(pose.r_deg)
    return pose.offset(dx_mm=along_mm * math.cos(r) - across_mm * math.sin(r),
                       dy_mm=along_mm * math.sin(r) + across_mm * math.cos(r))
