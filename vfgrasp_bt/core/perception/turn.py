"""The object's turn about the hand's z axis while the fingers close on it and squeeze it.

`AxisTurn` reads the principal axis of the object's image region (second-order moments),
unwrapped across 180 deg, and does not judge a nearly round region, whose axis is noise and flips
when the item is squashed. The axis is a poor turn sensor for a nearly round item seen obliquely
between two fingers: the oblique view foreshortens the item across the fingers, so a turn in the
world shows much smaller in the image and can show with the opposite sign, and the fingers hide a
changing part of the region as they close, which moves the axis while the item stands still.

`TurnTracker` follows the item's own texture instead: corners on the object region are tracked
from frame to frame (pyramidal Lucas-Kanade), both ends of every track are taken into the hand
frame with their depth through the cell's `camera_in_hand` mount, and the rotation of the
least-squares rigid fit (2D Kabsch on hand x-y) of the tracks that agree with one image-plane
similarity (RANSAC) is added up. Positive: counter-clockwise seen from above (from the palm,
hand +z).

Both are used the same way: `start(frame, obj)`, then `update(frame, obj)` every new frame -> the
turn since the start (deg), or None when this frame cannot judge it.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from vfgrasp_bt.core.camera_mount import CameraInHand
from vfgrasp_bt.core.perception.geometry import axis_angle_diff_deg, mask_at, region_elongation, sample_depth_m
from vfgrasp_bt.core.perception.segmentation import ObjectObservation
from vfgrasp_bt.core.types import Frame


class AxisTurn:
    """The turn of the object region's principal axis since `start` (deg, image plane); a region
    whose major / minor axis ratio is below `min_elongation` is followed silently (None)."""

    def __init__(self, min_elongation: float):
        self.min_elongation = min_elongation
        self.angle0_deg = 0.0

    def start(self, frame: Frame, obj: ObjectObservation) -> None:
        self.angle0_deg = obj.orientation_deg

    def update(self, frame: Frame, obj: ObjectObservation) -> float | None:
        if region_elongation(obj.mask) < self.min_elongation:
            self.angle0_deg = obj.orientation_deg  # a round region's axis means nothing: follow it
            return None
        return axis_angle_diff_deg(obj.orientation_deg, self.angle0_deg)


@dataclass(frozen=True)
class TurnSettings:
    max_corners: int = 60         # corners seeded on the object region every frame
    corner_quality: float = 0.01  # cv2.goodFeaturesToTrack quality level (share of the best corner)
    corner_spacing_px: int = 3
    erode_px: int = 5             # corners this close to the region's edge (finger, table) are not used
    lk_window_px: int = 15
    lk_levels: int = 2
    ransac_px: float = 1.0        # tracks off the common similarity by more than this are outliers
    min_tracks: int = 6           # fewer usable tracks: the frame adds nothing to the turn


def object_mask(frame: Frame, obj: ObjectObservation) -> np.ndarray:
    """The object's region as a full-frame uint8 mask."""
    h, w = frame.shape
    mask = np.zeros((h, w), np.uint8)
    x0, y0 = int(obj.roi[0]), int(obj.roi[1])
    sub = obj.mask[: max(0, h - y0), : max(0, w - x0)]
    mask[y0:y0 + sub.shape[0], x0:x0 + sub.shape[1]] = (sub > 0).astype(np.uint8) * 255
    return mask


def rigid_turn_deg(a: np.ndarray, b: np.ndarray) -> float:
    """Rotation (deg, counter-clockwise) of the least-squares rigid 2D fit taking points `a` to `b`."""
    a = a - a.mean(axis=0)
    b = b - b.mean(axis=0)
    h = a.T @ b
    return float(np.degrees(np.arctan2(h[0, 1] - h[1, 0], h[0, 0] + h[1, 1])))


class TurnTracker:
    """`start(frame, obj)`, then `update(frame, obj)` every new frame -> the turn since the start (deg)."""

    def __init__(self, mount: CameraInHand, settings: TurnSettings | None = None):
        self.mount = mount
        self.s = settings or TurnSettings()
        self.turn_deg = 0.0
        self.frames_used = 0
        self._grey: np.ndarray | None = None
        self._frame: Frame | None = None
        self._corners: np.ndarray | None = None

    def start(self, frame: Frame, obj: ObjectObservation) -> None:
        self.turn_deg = 0.0
        self.frames_used = 0
        self._seed(frame, obj)

    def _seed(self, frame: Frame, obj: ObjectObservation) -> None:
        grey = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2GRAY)
        mask = object_mask(frame, obj)
        if self.s.erode_px > 0:
            mask = cv2.erode(mask, np.ones((self.s.erode_px, self.s.erode_px), np.uint8))
        corners = cv2.goodFeaturesToTrack(grey, self.s.max_corners, self.s.corner_quality,
                                          self.s.corner_spacing_px, mask=mask)
        self._grey, self._frame = grey, frame
        self._corners = corners.reshape(-1, 2).astype(np.float32) if corners is not None else None

    def update(self, frame: Frame, obj: ObjectObservation | None) -> float:
        """Add the turn from the previous frame to this one (nothing when it cannot be measured)."""
        if self._grey is None:
            raise RuntimeError("TurnTracker.update before start")
        if obj is None:
            return self.turn_deg
        step = self._step(frame, obj)
        if step is not None:
            self.turn_deg += step
            self.frames_used += 1
        self._seed(frame, obj)
        return self.turn_deg

    def _step(self, frame: Frame, obj: ObjectObservation) -> float | None:
        if self._corners is None or len(self._corners) < self.s.min_tracks or self._frame is None:
            return None
        grey = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2GRAY)
        p0 = self._corners.reshape(-1, 1, 2)
        p1, status, _ = cv2.calcOpticalFlowPyrLK(
            self._grey, grey, p0, None, winSize=(self.s.lk_window_px, self.s.lk_window_px),
            maxLevel=self.s.lk_levels)
        a, b = p0.reshape(-1, 2), p1.reshape(-1, 2)
        h, w = frame.shape
        ok = (status.ravel() == 1) & (b[:, 0] >= 0) & (b[:, 1] >= 0) & (b[:, 0] <= w - 1) & (b[:, 1] <= h - 1)
        a, b = a[ok], b[ok]
        if len(a):
            mask = object_mask(frame, obj)
            on = mask_at(mask, (0, 0), b)
            a, b = a[on], b[on]
        if len(a) < self.s.min_tracks:
            return None
        _, inliers = cv2.estimateAffinePartial2D(a, b, method=cv2.RANSAC, ransacReprojThreshold=self.s.ransac_px)
        if inliers is not None:
            keep = inliers.ravel() == 1
            a, b = a[keep], b[keep]
        za, va = sample_depth_m(self._frame, a)
        zb, vb = sample_depth_m(frame, b)
        v = va & vb
        if v.sum() < self.s.min_tracks:
            return None
        ha = self.mount.pixels_to_hand_mm(frame.intrinsics, a[v], za[v])[:, :2]
        hb = self.mount.pixels_to_hand_mm(frame.intrinsics, b[v], zb[v])[:, :2]
        return rigid_turn_deg(ha, hb)
