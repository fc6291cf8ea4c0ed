"""Points on the object tracked with pyramidal Lucas-Kanade flow and lifted to 3D with the depth
image: the per-frame 3D displacement behind IfG3.

Seeds are contour points plus interior points on a grid whose spacing gives the requested count
(constant density). Points the tracker loses drop out; points without valid depth in either
frame do not count for that frame. Flow runs on the region around the object only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from vfgrasp_bt.core.perception.geometry import (
    Rect,
    bbox_to_rect,
    deproject,
    expand_rect,
    mask_at,
    sample_depth_m,
    union_rect,
)
from vfgrasp_bt.core.perception.segmentation import ObjectObservation
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.types import Frame


def seed_points(obj: ObjectObservation, count: int, contour_share: float) -> np.ndarray:
    """About `count` points (N, 2) float32 px: evenly along the contour plus an interior grid."""
    contour = obj.contour.reshape(-1, 2)
    n_contour = min(len(contour), round(count * contour_share))
    idx = (np.arange(n_contour) * (len(contour) / max(1, n_contour))).astype(np.intp)
    on_contour = contour[idx].astype(np.float32)
    n_inner = count - n_contour
    if n_inner <= 0 or obj.area_px <= 0:
        return on_contour
    step = math.sqrt(obj.area_px / n_inner)
    bx, by, bw, bh = obj.bbox
    xs = np.arange(bx + step / 2.0, bx + bw, step)
    ys = np.arange(by + step / 2.0, by + bh, step)
    gx, gy = np.meshgrid(xs, ys)
    gx, gy = gx.ravel(), gy.ravel()
    grid = np.stack([gx, gy], axis=1).astype(np.float32)  # tested on the mask as they are returned
    inner = grid[mask_at(obj.mask, (obj.roi[0], obj.roi[1]), grid)]
    if len(inner) > n_inner:
        inner = inner[np.linspace(0, len(inner) - 1, n_inner).astype(np.intp)]
    return np.concatenate([on_contour, inner])


def mask_kernel(settings: PerceptionSettings) -> np.ndarray | None:
    t = settings.track_mask_tolerance_px
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * t + 1, 2 * t + 1)) if t > 0 else None


def on_object(obj: ObjectObservation, pts: np.ndarray, kernel: np.ndarray | None = None) -> np.ndarray:
    """Which points (N, 2) px lie on the object's mask, grown by the kernel if given (points the
    flow dragged onto a finger or the table drop out; depth is only taken on the object)."""
    mask = cv2.dilate(obj.mask, kernel) if kernel is not None else obj.mask
    return mask_at(mask, (obj.roi[0], obj.roi[1]), pts)


def lk_params(settings: PerceptionSettings) -> dict:
    return {"winSize": (settings.lk_window_px, settings.lk_window_px), "maxLevel": settings.lk_levels,
            "criteria": (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, settings.lk_iterations,
                         settings.lk_epsilon_px)}


@dataclass(frozen=True, eq=False)
class TrackStep:
    """One frame of tracking: surviving points (px), 3D displacement (mm) of the points valid in
    both frames, their mean (None when no point counts), points lost, whether it re-seeded."""

    points_px: np.ndarray
    displacement_mm: np.ndarray
    mean_displacement_mm: float | None
    lost: int
    reseeded: bool

    @property
    def counted(self) -> int:
        return len(self.displacement_mm)


class PointTracker:
    """Tracks seeded object points from frame to frame on a region around the object."""

    def __init__(self, settings: PerceptionSettings | None = None):
        self.settings = settings or PerceptionSettings()
        self._lk = lk_params(self.settings)
        self._mask_kernel = mask_kernel(self.settings)
        self._points = np.empty((0, 2), np.float32)
        self._xyz = np.empty((0, 3))
        self._valid = np.empty(0, bool)
        self._grey: np.ndarray | None = None
        self._rect: Rect = (0, 0, 0, 0)

    @property
    def points_px(self) -> np.ndarray:
        return self._points

    def _rect_for(self, frame: Frame, obj: ObjectObservation) -> Rect:
        h, w = frame.shape
        margin = self.settings.roi_margin_px + self.settings.lk_window_px
        x0, y0, x1, y1 = expand_rect(bbox_to_rect(obj.bbox), margin, w, h)
        # start on the pyramid grid so every level samples like the whole-frame pyramid
        align = 1 << self.settings.lk_levels
        return (x0 - x0 % align, y0 - y0 % align, x1, y1)

    def _lift(self, frame: Frame, pts: np.ndarray, obj: ObjectObservation | None
              ) -> tuple[np.ndarray, np.ndarray]:
        s = self.settings
        z, valid = sample_depth_m(frame, pts, s.depth_min_mm / 1000.0, s.depth_max_mm / 1000.0)
        if obj is not None:
            valid &= on_object(obj, pts)  # a contour point's pixel may fall on the table's depth
        return deproject(pts, z, frame.intrinsics) * 1000.0, valid

    def seed(self, frame: Frame, obj: ObjectObservation) -> None:
        """Start tracking on `obj` in `frame`."""
        self._points = seed_points(obj, self.settings.track_points, self.settings.contour_point_share)
        self._xyz, self._valid = self._lift(frame, self._points, obj)
        self._rect = self._rect_for(frame, obj)
        x0, y0, x1, y1 = self._rect
        self._grey = cv2.cvtColor(frame.color_bgr[y0:y1, x0:x1], cv2.COLOR_BGR2GRAY)

    def step(self, frame: Frame, obj: ObjectObservation | None) -> TrackStep:
        """Track into `frame`; re-seed on `obj` when too few points remain."""
        if self._grey is None:
            raise RuntimeError("PointTracker.step before seed")
        prev_rect = self._rect
        next_rect = self._rect_for(frame, obj) if obj is not None else prev_rect
        u = union_rect(prev_rect, next_rect)
        grey_u = cv2.cvtColor(frame.color_bgr[u[1]:u[3], u[0]:u[2]], cv2.COLOR_BGR2GRAY)
        cur = grey_u[prev_rect[1] - u[1]:prev_rect[3] - u[1], prev_rect[0] - u[0]:prev_rect[2] - u[0]]
        n_before = len(self._points)
        if n_before:
            off = np.array(prev_rect[:2], np.float32)
            p0 = (self._points - off).reshape(-1, 1, 2)
            p1, status, err = cv2.calcOpticalFlowPyrLK(self._grey, cur, p0, None, **self._lk)
            p1 = p1.reshape(-1, 2) + off
            h, w = frame.shape
            ok = (status.ravel() == 1) & (err.ravel() <= self.settings.lk_max_error) & \
                (p1[:, 0] >= 0) & (p1[:, 0] <= w - 1) & (p1[:, 1] >= 0) & (p1[:, 1] <= h - 1)
            if obj is not None:
                ok &= on_object(obj, p1, self._mask_kernel)
            pts = p1[ok]
            xyz, valid = self._lift(frame, pts, obj)
            both = valid & self._valid[ok]
            disp = np.linalg.norm(xyz[both] - self._xyz[ok][both], axis=1)
            disp = disp[disp <= self.settings.max_point_step_mm]
        else:
            pts, xyz, valid = self._points, self._xyz, self._valid
            disp = np.empty(0)
        mean = float(disp.mean()) if len(disp) else None
        lost = n_before - len(pts)
        reseeded = False
        if obj is not None and len(pts) < self.settings.reseed_share * self.settings.track_points:
            self.seed(frame, obj)
            reseeded = True
        else:
            self._points, self._xyz, self._valid = pts, xyz, valid
            self._rect = next_rect
            self._grey = grey_u[next_rect[1] - u[1]:next_rect[3] - u[1], next_rect[0] - u[0]:next_rect[2] - u[0]]
        return TrackStep(self._points, disp, mean, lost, reseeded)
