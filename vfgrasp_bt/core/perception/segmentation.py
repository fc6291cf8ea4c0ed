"""Hand and object regions from their masks: the hand by its known colour, split into the left and
right finger, and the object's region from its colour model's mask (opened, largest region, filled).

All masks are uint8 (0 or 255). An observation keeps its mask only inside its region of interest
(`roi`, x0 y0 x1 y1) to stay cheap; `full_mask(shape)` gives the frame-sized mask.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import cv2
import numpy as np

from vfgrasp_bt.core.perception.geometry import Rect, region_moments
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.types import HAND_APPEARANCE, Frame, HandAppearance


def hand_mask(hsv: np.ndarray, hand: HandAppearance = HAND_APPEARANCE) -> np.ndarray:
    """Pixels in the hand's known HSV range."""
    return cv2.inRange(hsv, hand.hsv_low, hand.hsv_high)


def ellipse_kernel(size_px: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size_px, size_px))


@dataclass(frozen=True, eq=False)
class FingerObservation:
    """One finger as seen: centroid (x, y) px, area px^2, contour and bbox (x, y, w, h) in frame
    coordinates, its mask inside `roi`. Unseen fingers have area 0 and no centroid."""

    name: str
    centroid_px: tuple[float, float] | None
    area_px: float
    contour: np.ndarray | None
    bbox: tuple[int, int, int, int] | None
    mask: np.ndarray
    roi: Rect

    @property
    def visible(self) -> bool:
        return self.centroid_px is not None


@dataclass(frozen=True, eq=False)
class HandObservation:
    """The hand: one FingerObservation per finger and the total hand area (px^2)."""

    fingers: Mapping[str, FingerObservation]
    area_px: float

    def __getitem__(self, finger: str) -> FingerObservation:
        return self.fingers[finger]

    @property
    def all_visible(self) -> bool:
        return all(f.visible for f in self.fingers.values())

    @property
    def mean_centroid_px(self) -> tuple[float, float] | None:
        """Mean of the finger centroids, None unless every finger is seen."""
        cs = [f.centroid_px for f in self.fingers.values()]
        if not cs or any(c is None for c in cs):
            return None
        return (sum(c[0] for c in cs) / len(cs), sum(c[1] for c in cs) / len(cs))  # type: ignore[index]

    def full_mask(self, shape: tuple[int, int]) -> np.ndarray:
        out = np.zeros(shape[:2], np.uint8)
        for f in self.fingers.values():
            x0, y0, x1, y1 = f.roi
            np.maximum(out[y0:y1, x0:x1], f.mask, out=out[y0:y1, x0:x1])
        return out


@dataclass(frozen=True, eq=False)
class ObjectObservation:
    """The object as seen: filled mask inside `roi`, outer contour (frame coordinates), centroid
    (x, y) px, area px^2, principal-axis orientation (deg, moments), bbox (x, y, w, h)."""

    mask: np.ndarray
    roi: Rect
    contour: np.ndarray
    centroid_px: tuple[float, float]
    area_px: float
    orientation_deg: float
    bbox: tuple[int, int, int, int]

    def full_mask(self, shape: tuple[int, int]) -> np.ndarray:
        out = np.zeros(shape[:2], np.uint8)
        x0, y0, x1, y1 = self.roi
        out[y0:y1, x0:x1] = self.mask
        return out


def finger_observation(name: str, mask: np.ndarray, roi: Rect, settings: PerceptionSettings
                       ) -> FingerObservation:
    """A finger from its mask inside `roi`: the largest region is the finger."""
    area, cx, cy, _ = region_moments(mask, (roi[0], roi[1]))
    if area < max(1.0, settings.min_finger_area_px):
        return FingerObservation(name, None, 0.0, None, None, mask, roi)
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE, offset=roi[:2])
    contour = max(contours, key=cv2.contourArea)
    bbox = tuple(int(b) for b in cv2.boundingRect(mask))
    bbox = (bbox[0] + roi[0], bbox[1] + roi[1], bbox[2], bbox[3])
    return FingerObservation(name, (cx, cy), area, contour, bbox, mask, roi)  # type: ignore[arg-type]


def split_hand(mask: np.ndarray, roi: Rect, split_x: int, settings: PerceptionSettings
               ) -> dict[str, FingerObservation]:
    """Left finger = hand pixels left of column `split_x` (frame coordinates), right = the rest."""
    x0, y0, x1, y1 = roi
    cut = min(max(split_x - x0, 0), x1 - x0)
    left_roi = (x0, y0, x0 + cut, y1)
    right_roi = (x0 + cut, y0, x1, y1)
    return {"left": finger_observation("left", np.ascontiguousarray(mask[:, :cut]), left_roi, settings),
            "right": finger_observation("right", np.ascontiguousarray(mask[:, cut:]), right_roi, settings)}


def split_column(width: int, settings: PerceptionSettings) -> int:
    return round(width * settings.finger_split_x)


def largest_filled_contour(mask: np.ndarray, min_area_px: float) -> tuple[np.ndarray, np.ndarray] | None:
    """The largest outer contour of a binary mask and that region filled (holes closed), or None
    when there is none of at least `min_area_px`."""
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    areas = [cv2.contourArea(c) for c in contours]
    best = int(np.argmax(areas))
    if areas[best] < min_area_px:
        return None
    filled = np.zeros_like(mask)
    cv2.drawContours(filled, contours, best, 255, thickness=cv2.FILLED)
    return contours[best], filled


def object_observation(mask: np.ndarray, roi: Rect, settings: PerceptionSettings,
                       kernel: np.ndarray | None = None) -> ObjectObservation | None:
    """The object from its colour mask inside `roi`: opened, largest outer contour, filled."""
    if kernel is None:
        kernel = ellipse_kernel(settings.morph_kernel_px)
    if settings.morph_kernel_px > 1:
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel)
    largest = largest_filled_contour(mask, settings.min_object_area_px)
    if largest is None:
        return None
    contour, filled = largest
    area, cx, cy, angle = region_moments(filled, (roi[0], roi[1]))
    bx, by, bw, bh = cv2.boundingRect(contour)
    return ObjectObservation(filled, roi, contour + np.array([roi[0], roi[1]], np.int32), (cx, cy), area,
                             angle, (bx + roi[0], by + roi[1], bw, bh))


def observe_hand_full(frame: Frame, settings: PerceptionSettings, hand: HandAppearance = HAND_APPEARANCE,
                      hsv: np.ndarray | None = None) -> HandObservation:
    """The hand from the whole frame (the reference and the first frame of a Perceiver)."""
    if hsv is None:
        hsv = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2HSV)
    h, w = hsv.shape[:2]
    fingers = split_hand(hand_mask(hsv, hand), (0, 0, w, h), split_column(w, settings), settings)
    return HandObservation(fingers, sum(f.area_px for f in fingers.values()))
