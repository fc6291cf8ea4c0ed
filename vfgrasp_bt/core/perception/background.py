"""The empty scene and what appears in front of it: the background model averaged from frames of
the empty scene, and the object found as the largest change from it, with the colour model learnt
from the pixels inside that change."""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from vfgrasp_bt.core.errors import PerceptionError
from vfgrasp_bt.core.perception.colour_model import IndistinctColours, ObjectModel
from vfgrasp_bt.core.perception.depth_mask import DepthModel, nearer_share
from vfgrasp_bt.core.perception.geometry import region_moments
from vfgrasp_bt.core.perception.segmentation import ellipse_kernel, hand_mask, largest_filled_contour
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.types import HAND_APPEARANCE, Frame, HandAppearance

_BG_SAMPLE_STEP = 4  # background pixels kept (every 4th row and column) to check colour models


@dataclass(frozen=True, eq=False)
class Background:
    """The empty scene: mean grey, mean depth (0 where never measured), mean colour, hand mask.

    `grey_noise` is the median per-pixel standard deviation of grey over the averaged frames.
    """

    grey: np.ndarray
    depth_m: np.ndarray
    color_bgr: np.ndarray
    hand_mask: np.ndarray
    grey_noise: float
    frame_count: int
    hand_area_px: int
    hsv_sample: np.ndarray = field(repr=False)

    @property
    def shape(self) -> tuple[int, int]:
        return self.grey.shape[:2]


class BackgroundBuilder:
    """Averages frames of the empty scene: `BackgroundBuilder().add(f1).add(f2).build()`."""

    def __init__(self, hand: HandAppearance = HAND_APPEARANCE):
        self.hand = hand
        self.count = 0
        self._grey: np.ndarray | None = None
        self._grey2: np.ndarray | None = None
        self._color: np.ndarray | None = None
        self._depth: np.ndarray | None = None
        self._depth_n: np.ndarray | None = None
        self._depth_scale_m = 0.0

    def add(self, frame: Frame) -> BackgroundBuilder:
        grey = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2GRAY).astype(np.float64)
        depth = frame.depth_m().astype(np.float64)
        if self._grey is None:
            self._grey = np.zeros_like(grey)
            self._grey2 = np.zeros_like(grey)
            self._color = np.zeros(frame.color_bgr.shape, np.float64)
            self._depth = np.zeros_like(depth)
            self._depth_n = np.zeros(depth.shape, np.int32)
        elif grey.shape != self._grey.shape:
            raise PerceptionError(f"background frame {frame.index} is {grey.shape[1]}x{grey.shape[0]} px, "
                                  f"earlier frames are {self._grey.shape[1]}x{self._grey.shape[0]} px")
        assert self._grey2 is not None and self._color is not None and self._depth is not None
        assert self._depth_n is not None
        self._grey += grey
        self._grey2 += grey * grey
        self._color += frame.color_bgr
        valid = depth > 0
        self._depth[valid] += depth[valid]
        self._depth_n += valid
        self.count += 1
        return self

    def build(self) -> Background:
        if self._grey is None:
            raise PerceptionError("the background needs at least one frame of the empty scene")
        assert self._grey2 is not None and self._color is not None and self._depth is not None
        assert self._depth_n is not None
        n = self.count
        grey = self._grey / n
        var = np.maximum(self._grey2 / n - grey * grey, 0.0)
        noise = float(np.median(np.sqrt(var))) if n > 1 else 0.0
        depth = np.where(self._depth_n > 0, self._depth / np.maximum(self._depth_n, 1), 0.0)
        color = np.clip(np.rint(self._color / n), 0, 255).astype(np.uint8)
        hsv = cv2.cvtColor(color, cv2.COLOR_BGR2HSV)
        hmask = hand_mask(hsv, self.hand)
        s = _BG_SAMPLE_STEP
        sample_keep = hmask[::s, ::s] == 0
        sample = hsv[::s, ::s][sample_keep]
        return Background(grey.astype(np.float32), depth.astype(np.float32), color, hmask, noise, n,
                          int(cv2.countNonZero(hmask)), sample)


@dataclass(frozen=True, eq=False)
class Detection:
    """A detected object: its difference contour, filled mask (frame sized), centroid, area and
    the colour model estimated from the pixels inside the contour."""

    contour: np.ndarray
    mask: np.ndarray
    centroid_px: tuple[float, float]
    area_px: float
    model: ObjectModel


@dataclass(frozen=True, eq=False)
class Change:
    """The largest change from the background: its contour, filled mask (frame sized), area and
    centroid, with what `detect_object` goes on from (the frame's HSV and depth, the pixels left out
    as the hand's)."""

    contour: np.ndarray
    mask: np.ndarray
    centroid_px: tuple[float, float]
    area_px: float
    hsv: np.ndarray
    depth_m: np.ndarray
    excluded: np.ndarray


def find_change(background: Background, frame: Frame, settings: PerceptionSettings,
                hand: HandAppearance = HAND_APPEARANCE) -> Change | None:
    """The largest change from the background, or None when nothing is there (no colour model: what
    `wait_for_object` needs each frame, at a fraction of `detect_object`'s cost).

    Changed = grey difference above max(threshold, k * noise) or depth nearer by more than the depth
    threshold. Hand-coloured pixels (now or in the background) are left out, so fingers that moved
    between background and this frame are not taken for the object. Raises PerceptionError when
    a hand-coloured region appeared (an object coloured like the hand)."""
    if frame.color_bgr.shape[:2] != background.shape:
        raise PerceptionError(f"frame {frame.index} is {frame.shape[1]}x{frame.shape[0]} px but the "
                              f"background is {background.shape[1]}x{background.shape[0]} px")
    grey = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2GRAY).astype(np.float32)
    thr = max(settings.diff_threshold_grey, settings.noise_sigma_factor * background.grey_noise)
    changed = (cv2.absdiff(grey, background.grey) > thr)
    depth = frame.depth_m()
    nearer = (depth > 0) & (background.depth_m > 0) & \
        (background.depth_m - depth > settings.diff_threshold_depth_mm / 1000.0)
    changed |= nearer
    hsv = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2HSV)
    hand_now = hand_mask(hsv, hand)
    grown = cv2.countNonZero(hand_now) - background.hand_area_px
    if grown > max(settings.min_object_area_px, 0.15 * background.hand_area_px):
        raise PerceptionError(
            f"a hand-coloured region of about {grown} px^2 appeared in front of the background: the object "
            f"is coloured like the hand (HSV {hand.hsv_low}..{hand.hsv_high}) and cannot be told from it")
    excluded = cv2.bitwise_or(hand_now, background.hand_mask)
    if settings.hand_exclusion_px > 0:
        excluded = cv2.dilate(excluded, ellipse_kernel(2 * settings.hand_exclusion_px + 1))
    diff = np.where(changed & (excluded == 0), np.uint8(255), np.uint8(0))
    if settings.morph_kernel_px > 1:
        k = ellipse_kernel(settings.morph_kernel_px)
        diff = cv2.morphologyEx(diff, cv2.MORPH_OPEN, k)
        diff = cv2.morphologyEx(diff, cv2.MORPH_CLOSE, k)
    largest = largest_filled_contour(diff, settings.min_object_area_px)
    if largest is None:
        return None
    contour, filled = largest
    area, cx, cy, _ = region_moments(filled)
    return Change(contour, filled, (cx, cy), area, hsv, depth, excluded)


def detect_object(background: Background, frame: Frame, settings: PerceptionSettings,
                  hand: HandAppearance = HAND_APPEARANCE) -> Detection | None:
    """Find the object as the largest change from the background (`find_change`) and estimate its
    colour model from the pixels inside it; None when nothing is there.

    Raises PerceptionError when the object's colours overlap the hand's range (or a hand-coloured
    region appeared), or when no colour tells it from the empty scene and depth does not either (too
    little of it stands out by the depth threshold; `depth_model_min_share`). When depth does, the
    model is depth alone.
    """
    change = find_change(background, frame, settings, hand)
    if change is None:
        return None
    filled, area, depth = change.mask, change.area_px, change.depth_m
    inner = cv2.erode(filled, ellipse_kernel(3)) if area > 50 else filled
    inner &= cv2.bitwise_not(change.excluded)
    pixels = change.hsv[inner > 0]
    bg_sample = _background_sample_outside(background, filled)
    try:
        model = ObjectModel.from_pixels(pixels, settings, hand, bg_sample)
    except IndistinctColours as e:
        if settings.depth_model_min_share <= 0:
            raise IndistinctColours(f"{e} (segmenting by depth is off: depth_model_min_share 0)") from None
        share = nearer_share(background.depth_m, depth, inner, settings.diff_threshold_depth_mm)
        if share < settings.depth_model_min_share:
            raise IndistinctColours(f"{e}, and only {share:.0%} of it stands out of the empty scene by "
                                    f"{settings.diff_threshold_depth_mm:g} mm in depth (less than "
                                    f"depth_model_min_share {settings.depth_model_min_share:.0%})") from None
        model = ObjectModel((), DepthModel(background.depth_m, settings.diff_threshold_depth_mm))
    return Detection(change.contour, filled, change.centroid_px, area, model)


def _background_sample_outside(background: Background, object_mask: np.ndarray) -> np.ndarray:
    """The background's HSV sample without the pixels the object now covers."""
    s = _BG_SAMPLE_STEP
    keep = background.hand_mask[::s, ::s] == 0
    outside = object_mask[::s, ::s][keep] == 0
    return background.hsv_sample[outside]
