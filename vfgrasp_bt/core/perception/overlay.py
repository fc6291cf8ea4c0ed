"""Debug images like the paper's figures: hand contour blue, object red, hand/object overlap
magenta, centroids, tracked points, the object's principal axis and the drop distance line."""

from __future__ import annotations

import math

import cv2
import numpy as np

from vfgrasp_bt.core.perception.contact import band_kernel
from vfgrasp_bt.core.perception.pipeline import Observation
from vfgrasp_bt.core.types import Frame

BLUE = (255, 0, 0)
RED = (0, 0, 255)
MAGENTA = (255, 0, 255)
YELLOW = (0, 255, 255)
GREEN = (0, 255, 0)
WHITE = (255, 255, 255)


def _pt(p: tuple[float, float]) -> tuple[int, int]:
    return (round(p[0]), round(p[1]))


def draw_overlay(frame: Frame, obs: Observation, tracked_points: np.ndarray | None = None,
                 principal_axis: bool = True, distance_line: bool = True, tolerance_px: int | None = None,
                 text: list[str] | tuple[str, ...] = (), thickness: int = 1) -> np.ndarray:
    """A BGR copy of the frame with the observation drawn on it (the frame is not changed)."""
    img = frame.color_bgr.copy()
    shape = img.shape[:2]
    scale = max(1, round(shape[1] / 640))
    t = thickness * scale
    if obs.obj is not None and any(f.visible for f in obs.hand.fingers.values()):
        tol = tolerance_px if tolerance_px is not None else (obs.contact.tolerance_px if obs.contact else 2)
        hand = obs.hand.full_mask(shape)
        if tol > 0:
            hand = cv2.dilate(hand, band_kernel(tol))
        overlap = cv2.bitwise_and(hand, obs.obj.full_mask(shape)) > 0
        img[overlap] = MAGENTA
    for f in obs.hand.fingers.values():
        if f.contour is not None:
            cv2.drawContours(img, [f.contour], -1, BLUE, t)
        if f.centroid_px is not None:
            cv2.circle(img, _pt(f.centroid_px), 3 * scale, BLUE, -1)
    if obs.obj is not None:
        o = obs.obj
        cv2.drawContours(img, [o.contour], -1, RED, t)
        cv2.circle(img, _pt(o.centroid_px), 3 * scale, RED, -1)
        if principal_axis:
            half = 0.5 * math.hypot(o.bbox[2], o.bbox[3])
            a = math.radians(o.orientation_deg)
            dx, dy = half * math.cos(a), half * math.sin(a)
            cx, cy = o.centroid_px
            cv2.line(img, _pt((cx - dx, cy - dy)), _pt((cx + dx, cy + dy)), YELLOW, t)
        mid = obs.hand.mean_centroid_px
        if distance_line and mid is not None:
            cv2.line(img, _pt(mid), _pt(o.centroid_px), WHITE, t)
            cv2.circle(img, _pt(mid), 3 * scale, WHITE, -1)
    if tracked_points is not None:
        for u, v in np.asarray(tracked_points).reshape(-1, 2):
            cv2.circle(img, _pt((u, v)), scale, GREEN, -1)
    for i, line in enumerate(text):
        cv2.putText(img, line, (8 * scale, (18 + 18 * i) * scale), cv2.FONT_HERSHEY_SIMPLEX, 0.5 * scale,
                    WHITE, scale, cv2.LINE_AA)
    return img
