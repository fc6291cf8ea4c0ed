"""Contact per finger: object pixels within a tolerance band around the finger (the overlap of
the hand and object contours), and whether that overlap exceeds the contact threshold."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import cv2
import numpy as np

from vfgrasp_bt.core.perception.geometry import Rect, bbox_to_rect, crop_to, expand_rect, intersect_rect
from vfgrasp_bt.core.perception.segmentation import FingerObservation, HandObservation, ObjectObservation
from vfgrasp_bt.core.perception.settings import PerceptionSettings


@dataclass(frozen=True)
class FingerContact:
    overlap_px: int
    in_contact: bool


@dataclass(frozen=True)
class Contact:
    """Per-finger overlap (pixels) and contact flag; the band and threshold used."""

    fingers: Mapping[str, FingerContact]
    tolerance_px: int
    threshold_px: float

    def __getitem__(self, finger: str) -> FingerContact:
        return self.fingers[finger]

    def overlap_px(self, finger: str) -> int:
        return self.fingers[finger].overlap_px

    @property
    def any(self) -> bool:
        return any(f.in_contact for f in self.fingers.values())

    @property
    def all(self) -> bool:
        return bool(self.fingers) and all(f.in_contact for f in self.fingers.values())


def band_kernel(tolerance_px: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * tolerance_px + 1, 2 * tolerance_px + 1))


def finger_overlap_px(finger: FingerObservation, obj: ObjectObservation, tolerance_px: int,
                      width: int, height: int, kernel: np.ndarray | None = None) -> int:
    """Object pixels within `tolerance_px` of the finger, computed only where both can meet."""
    if not finger.visible or finger.bbox is None:
        return 0
    reach = expand_rect(bbox_to_rect(finger.bbox), tolerance_px, width, height)
    region = intersect_rect(reach, bbox_to_rect(obj.bbox))
    if region is None:
        return 0
    # the finger mask around the region, wide enough for the dilation to be exact inside it
    around: Rect = expand_rect(region, tolerance_px, width, height)
    fmask = crop_to(finger.mask, finger.roi, around)
    if tolerance_px > 0:
        fmask = cv2.dilate(fmask, band_kernel(tolerance_px) if kernel is None else kernel)
    x0, y0 = region[0] - around[0], region[1] - around[1]
    band = fmask[y0:y0 + region[3] - region[1], x0:x0 + region[2] - region[0]]
    omask = crop_to(obj.mask, obj.roi, region)
    return int(cv2.countNonZero(cv2.bitwise_and(band, omask)))


def contact(hand: HandObservation, obj: ObjectObservation | None, settings: PerceptionSettings,
            shape: tuple[int, int], kernel: np.ndarray | None = None) -> Contact:
    """Contact of every finger with the object (no object: no contact)."""
    tol, thr = settings.contact_tolerance_px, settings.contact_threshold_px
    h, w = shape[:2]
    out = {}
    for name, finger in hand.fingers.items():
        px = 0 if obj is None else finger_overlap_px(finger, obj, tol, w, h, kernel)
        out[name] = FingerContact(px, px > thr)
    return Contact(out, tol, thr)
