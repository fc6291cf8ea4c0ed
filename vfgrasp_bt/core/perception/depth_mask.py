"""The object as what stands out of the empty scene in depth.

A colour model fails when the object's colours also fill the empty scene (white tofu on a grey
table). The D405 still sees it: its top is nearer the camera than the table was when the
background was captured, by about the object's height (a 35 mm block stands out by 35 mm). The
camera rides on the arm, so this holds in the pose the background was taken in (grasp, place),
and while the object is carried the table falls away behind it and only the held object stays
nearer. Hand pixels are always nearer too; they are left out by the hand's colour.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from vfgrasp_bt.core.perception.geometry import Rect
from vfgrasp_bt.core.types import HAND_APPEARANCE, HandAppearance

_HAND_EDGE_KERNEL = np.ones((3, 3), np.uint8)
"""The hand's colour mask grown by 1 px: its antialiased rim is not hand-coloured but is near."""


@dataclass(frozen=True, eq=False)
class DepthModel:
    """Pixels nearer than the background depth by more than `min_height_mm` (both measured), not
    hand-coloured. `background_depth_m` is the empty scene's mean depth (0: never measured)."""

    background_depth_m: np.ndarray
    min_height_mm: float

    def mask(self, depth_m: np.ndarray, hsv: np.ndarray, roi: Rect | None = None,
             hand: HandAppearance = HAND_APPEARANCE) -> np.ndarray:
        """uint8 mask (0/255) over `depth_m` / `hsv`, which cover `roi` of the frame (None: all)."""
        bg = self.background_depth_m
        if roi is not None:
            x0, y0, x1, y1 = roi
            bg = bg[y0:y1, x0:x1]
        if bg.shape != depth_m.shape[:2]:
            return np.zeros(depth_m.shape[:2], np.uint8)
        near = (depth_m > 0) & (bg > 0) & (bg - depth_m > self.min_height_mm / 1000.0)
        hand_px = cv2.dilate(cv2.inRange(hsv, hand.hsv_low, hand.hsv_high), _HAND_EDGE_KERNEL)
        return np.where(near & (hand_px == 0), np.uint8(255), np.uint8(0))

    def __str__(self) -> str:
        return f"depth: nearer than the empty scene by > {self.min_height_mm:g} mm"


def nearer_share(background_depth_m: np.ndarray, depth_m: np.ndarray, region: np.ndarray,
                 min_height_mm: float) -> float:
    """Share of the `region` (uint8 mask, frame sized) that is nearer than the background by more
    than `min_height_mm`: how well depth alone sees the object there."""
    inside = region > 0
    n = int(inside.sum())
    if n == 0:
        return 0.0
    bg, d = background_depth_m[inside], depth_m[inside]
    near = (d > 0) & (bg > 0) & (bg - d > min_height_mm / 1000.0)
    return float(near.sum()) / n


__all__ = ["DepthModel", "nearer_share"]
