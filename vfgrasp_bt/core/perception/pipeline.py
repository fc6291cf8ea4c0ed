"""The per-frame perception step: hand, object (once its colour model is known) and contact,
computed on regions of interest around where the fingers and the object were in the last frame.

A region falls back to the whole frame (or the finger's half of it) when there is no previous
position or the region turns out too small (the mask touches its inner border), so the results
equal the full-frame reference (`naive.py`) whenever that would find the same regions.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from vfgrasp_bt.core.perception import contact as contact_mod
from vfgrasp_bt.core.perception.colour_model import ObjectModel
from vfgrasp_bt.core.perception.contact import Contact
from vfgrasp_bt.core.perception.geometry import Rect, bbox_to_rect, expand_rect, intersect_rect
from vfgrasp_bt.core.perception.segmentation import (
    FingerObservation,
    HandObservation,
    ObjectObservation,
    ellipse_kernel,
    finger_observation,
    hand_mask,
    object_observation,
    split_column,
)
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.types import FINGERS, HAND_APPEARANCE, Frame, HandAppearance


@dataclass(frozen=True, eq=False)
class Observation:
    """What one frame shows: the hand, the object (None without a model or when not seen), contact."""

    hand: HandObservation
    obj: ObjectObservation | None
    contact: Contact | None
    frame_index: int = 0
    timestamp_s: float = 0.0


def _touches_inner_border(mask: np.ndarray, roi: Rect, bounds: Rect) -> bool:
    """Whether the mask reaches an edge of `roi` that is not also an edge of `bounds`."""
    x0, y0, x1, y1 = roi
    return bool((y0 > bounds[1] and mask[0].any()) or (y1 < bounds[3] and mask[-1].any())
                or (x0 > bounds[0] and mask[:, 0].any()) or (x1 < bounds[2] and mask[:, -1].any()))


class Perceiver:
    """Stateful, cheap per-frame perception; call `reset()` when the scene changes abruptly."""

    def __init__(self, settings: PerceptionSettings | None = None, hand: HandAppearance = HAND_APPEARANCE):
        self.settings = settings or PerceptionSettings()
        self.hand = hand
        self._kernel = ellipse_kernel(self.settings.morph_kernel_px)
        self._band = contact_mod.band_kernel(self.settings.contact_tolerance_px)
        self.reset()

    def reset(self) -> None:
        self._finger_rects: dict[str, Rect | None] = dict.fromkeys(FINGERS)
        self._object_rect: Rect | None = None

    def observe(self, frame: Frame, model: ObjectModel | None) -> Observation:
        hand = self.observe_hand(frame)
        obj = self.observe_object(frame, model) if model is not None else None
        con = self.contact(hand, obj, frame.shape) if model is not None else None
        return Observation(hand, obj, con, frame.index, frame.timestamp_s)

    def _finger(self, img: np.ndarray, name: str, roi: Rect) -> FingerObservation:
        x0, y0, x1, y1 = roi
        hsv = cv2.cvtColor(img[y0:y1, x0:x1], cv2.COLOR_BGR2HSV)
        return finger_observation(name, hand_mask(hsv, self.hand), roi, self.settings)

    def observe_hand(self, frame: Frame) -> HandObservation:
        img = frame.color_bgr
        h, w = img.shape[:2]
        split = split_column(w, self.settings)
        halves: dict[str, Rect] = {"left": (0, 0, split, h), "right": (split, 0, w, h)}
        fingers = {}
        for name in FINGERS:
            half = halves[name]
            prev = self._finger_rects[name]
            roi = intersect_rect(prev, half) if prev is not None else None
            obs = None
            if roi is not None:
                obs = self._finger(img, name, roi)
                if not obs.visible or _touches_inner_border(obs.mask, roi, half):
                    obs = None
            if obs is None:
                obs = self._finger(img, name, half)
            fingers[name] = obs
            self._finger_rects[name] = (expand_rect(bbox_to_rect(obs.bbox), self.settings.roi_margin_px, w, h)
                                        if obs.bbox is not None else None)
        return HandObservation(fingers, sum(f.area_px for f in fingers.values()))

    def _object(self, img: np.ndarray, depth_m: np.ndarray | None, model: ObjectModel, roi: Rect
                ) -> ObjectObservation | None:
        x0, y0, x1, y1 = roi
        hsv = cv2.cvtColor(img[y0:y1, x0:x1], cv2.COLOR_BGR2HSV)
        depth = depth_m[y0:y1, x0:x1] if depth_m is not None else None
        return object_observation(model.mask(hsv, depth, roi), roi, self.settings, self._kernel)

    def observe_object(self, frame: Frame, model: ObjectModel) -> ObjectObservation | None:
        img = frame.color_bgr
        depth_m = frame.depth_m() if model.depth is not None else None
        h, w = img.shape[:2]
        full: Rect = (0, 0, w, h)
        obs = None
        searched_full = self._object_rect is None
        if self._object_rect is not None:
            roi = self._object_rect
            obs = self._object(img, depth_m, model, roi)
            if obs is None or _touches_inner_border(obs.mask, roi, full):
                obs = None
                searched_full = True
        if searched_full:
            obs = self._object(img, depth_m, model, full)
        self._object_rect = (expand_rect(bbox_to_rect(obs.bbox), self.settings.roi_margin_px, w, h)
                             if obs is not None else None)
        return obs

    def contact(self, hand: HandObservation, obj: ObjectObservation | None, shape: tuple[int, int]) -> Contact:
        return contact_mod.contact(hand, obj, self.settings, shape, self._band)
