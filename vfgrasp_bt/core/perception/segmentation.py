"""Segmentation: background model, object detection by background difference, the object's colour
model (several hue clusters, reds wrapping around hue 0/180; depth where no colour tells the
object from the empty scene), hand and object masks, and the hand split into the left and right
finger.

All masks are uint8 (0 or 255). An observation keeps its mask only inside its region of interest
(`roi`, x0 y0 x1 y1) to stay cheap; `full_mask(shape)` gives the frame-sized mask.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import cv2
import numpy as np

from vfgrasp_bt.core.errors import PerceptionError
from vfgrasp_bt.core.perception.depth_mask import DepthModel, nearer_share
from vfgrasp_bt.core.perception.geometry import Rect, region_moments
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.types import FINGERS, HAND_APPEARANCE, Frame, HandAppearance

_BG_SAMPLE_STEP = 4  # background pixels kept (every 4th row and column) to check colour models


def hand_mask(hsv: np.ndarray, hand: HandAppearance = HAND_APPEARANCE) -> np.ndarray:
    """Pixels in the hand's known HSV range."""
    return cv2.inRange(hsv, hand.hsv_low, hand.hsv_high)


def ellipse_kernel(size_px: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size_px, size_px))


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


@dataclass(frozen=True)
class HsvRange:
    """One colour cluster: hue h_lo..h_hi (wrapping through 179/0 when h_lo > h_hi), S and V ranges."""

    h_lo: int
    h_hi: int
    s_lo: int
    s_hi: int
    v_lo: int
    v_hi: int
    share: float = 0.0

    @property
    def wraps(self) -> bool:
        return self.h_lo > self.h_hi

    def intervals(self) -> list[tuple[tuple[int, int, int], tuple[int, int, int]]]:
        """The (low, high) bounds for cv2.inRange; two when the hue wraps."""
        if self.wraps:
            return [((self.h_lo, self.s_lo, self.v_lo), (179, self.s_hi, self.v_hi)),
                    ((0, self.s_lo, self.v_lo), (self.h_hi, self.s_hi, self.v_hi))]
        return [((self.h_lo, self.s_lo, self.v_lo), (self.h_hi, self.s_hi, self.v_hi))]

    def overlaps(self, low: tuple[int, int, int], high: tuple[int, int, int]) -> bool:
        """Whether this cluster shares any HSV value with the box low..high (no hue wrap in the box)."""
        if self.s_hi < low[1] or self.s_lo > high[1] or self.v_hi < low[2] or self.v_lo > high[2]:
            return False
        return any(lo[0] <= high[0] and hi[0] >= low[0] for lo, hi in self.intervals())

    def contains(self, hsv_pixels: np.ndarray) -> np.ndarray:
        h, s, v = hsv_pixels[:, 0], hsv_pixels[:, 1], hsv_pixels[:, 2]
        hue = (h >= self.h_lo) | (h <= self.h_hi) if self.wraps else (h >= self.h_lo) & (h <= self.h_hi)
        return hue & (s >= self.s_lo) & (s <= self.s_hi) & (v >= self.v_lo) & (v <= self.v_hi)

    def __str__(self) -> str:
        return f"H {self.h_lo}..{self.h_hi} S {self.s_lo}..{self.s_hi} V {self.v_lo}..{self.v_hi}"


class IndistinctColours(PerceptionError):
    """None of the object's colours can be told from the empty scene."""


@dataclass(frozen=True)
class ObjectModel:
    """The object's colours as HSV clusters; its mask is the union of the clusters' ranges, and of
    the depth model's mask when there is one (an object whose colours the empty scene also has)."""

    clusters: tuple[HsvRange, ...]
    depth: DepthModel | None = field(default=None, compare=False)

    def mask(self, hsv: np.ndarray, depth_m: np.ndarray | None = None, roi: Rect | None = None) -> np.ndarray:
        """The object's pixels in `hsv` (and `depth_m`, same size), which cover `roi` of the frame
        (None: the whole frame). Without `depth_m` only the colour clusters count."""
        out: np.ndarray | None = None
        for c in self.clusters:
            for lo, hi in c.intervals():
                m = cv2.inRange(hsv, lo, hi)
                out = m if out is None else cv2.bitwise_or(out, m, dst=out)
        if self.depth is not None and depth_m is not None:
            m = self.depth.mask(depth_m, hsv, roi)
            out = m if out is None else cv2.bitwise_or(out, m, dst=out)
        if out is None:
            return np.zeros(hsv.shape[:2], np.uint8)
        return out

    def contains(self, hsv_pixels: np.ndarray) -> np.ndarray:
        out = np.zeros(len(hsv_pixels), bool)
        for c in self.clusters:
            out |= c.contains(hsv_pixels)
        return out

    def __str__(self) -> str:
        return "; ".join([*(str(c) for c in self.clusters), *([str(self.depth)] if self.depth else [])])

    @classmethod
    def from_pixels(cls, hsv_pixels: np.ndarray, settings: PerceptionSettings,
                    hand: HandAppearance = HAND_APPEARANCE,
                    background_hsv: np.ndarray | None = None) -> ObjectModel:
        """Colour clusters of the object's pixels (N, 3) HSV.

        Chromatic pixels are grouped by runs of populated hue bins on the hue circle (so a red run
        through 179/0 is one cluster); achromatic pixels (low S or V) form one more cluster.
        Clusters sharing colours with the hand raise PerceptionError; clusters that also match much
        of the empty scene (`background_hsv`) are dropped since they cannot tell the object apart.
        """
        px = np.asarray(hsv_pixels, np.uint8).reshape(-1, 3)
        n = len(px)
        if n == 0:
            raise PerceptionError("no object pixels to build a colour model from")
        h = px[:, 0].astype(np.intp)
        s, v = px[:, 1], px[:, 2]
        chroma = (s >= settings.colour_min_saturation) & (v >= settings.colour_min_value)
        hist = np.bincount(h[chroma], minlength=180)[:180].astype(np.float64) / n
        smooth = (np.roll(hist, 1) + 2.0 * hist + np.roll(hist, -1)) / 4.0
        active = smooth >= settings.hue_bin_min_fraction
        candidates: list[HsvRange] = []
        for lo, hi in _circular_runs(active):
            in_run = (h >= lo) & (h <= hi) if lo <= hi else (h >= lo) | (h <= hi)
            members = chroma & in_run
            share = float(members.sum()) / n
            if share < settings.min_cluster_fraction:
                continue
            m = settings.hue_margin
            if (hi - lo) % 180 + 1 + 2 * m >= 180:
                h_lo, h_hi = 0, 179
            else:
                h_lo, h_hi = (lo - m) % 180, (hi + m) % 180
            s_lo, s_hi = _spread(s[members], settings)
            v_lo, v_hi = _spread(v[members], settings)
            candidates.append(HsvRange(h_lo, h_hi, max(s_lo, settings.colour_min_saturation), s_hi,
                                       max(v_lo, settings.colour_min_value), v_hi, share))
        achroma = ~chroma
        share = float(achroma.sum()) / n
        if share >= settings.min_cluster_fraction:
            s_lo, s_hi = _spread(s[achroma], settings)
            v_lo, v_hi = _spread(v[achroma], settings)
            candidates.append(HsvRange(0, 179, s_lo, s_hi, v_lo, v_hi, share))
        for c in candidates:
            if c.overlaps(hand.hsv_low, hand.hsv_high):
                raise PerceptionError(
                    f"the object's colour ({c}, {c.share:.0%} of its pixels) overlaps the hand's HSV "
                    f"range {hand.hsv_low}..{hand.hsv_high}: the hand cannot be told from the object")
        kept = []
        for c in candidates:
            if background_hsv is not None and len(background_hsv):
                match = float(c.contains(background_hsv).mean())
                if match > settings.max_background_match:
                    continue
            kept.append(c)
        if not kept:
            raise IndistinctColours(
                f"none of the object's colours ({'; '.join(str(c) for c in candidates) or 'none'}) "
                f"can be told from the empty scene")
        return cls(tuple(kept))


def _spread(values: np.ndarray, settings: PerceptionSettings) -> tuple[int, int]:
    p = settings.colour_percentile
    lo, hi = np.percentile(values, (p, 100.0 - p))
    return (max(0, math.floor(lo) - settings.sv_margin), min(255, math.ceil(hi) + settings.sv_margin))


def _circular_runs(active: np.ndarray) -> list[tuple[int, int]]:
    """Runs of True on a circle of bins as (first, last); a run may wrap (first > last)."""
    n = len(active)
    if active.all():
        return [(0, n - 1)]
    if not active.any():
        return []
    start = int(np.flatnonzero(~active)[0])  # rotate so the scan starts on an inactive bin
    runs = []
    run_start = None
    for k in range(1, n + 1):
        i = (start + k) % n
        if active[i] and run_start is None:
            run_start = i
        elif not active[i] and run_start is not None:
            runs.append((run_start, (i - 1) % n))
            run_start = None
    return runs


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


@dataclass(frozen=True, eq=False)
class Detection:
    """A detected object: its difference contour, filled mask (frame sized), centroid, area and
    the colour model estimated from the pixels inside the contour."""

    contour: np.ndarray
    mask: np.ndarray
    centroid_px: tuple[float, float]
    area_px: float
    model: ObjectModel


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


def detect_object(background: Background, frame: Frame, settings: PerceptionSettings,
                  hand: HandAppearance = HAND_APPEARANCE) -> Detection | None:
    """Find the object as the largest change from the background; None when nothing is there.

    Changed = grey difference above max(threshold, k * noise) or depth nearer by more than the depth
    threshold. Hand-coloured pixels (now or in the background) are left out, so fingers that moved
    between background and this frame are not taken for the object. Raises PerceptionError when
    the object's colours overlap the hand's range (or a hand-coloured region appeared), or when no
    colour tells it from the empty scene and depth does not either (too little of it stands out by
    the depth threshold; `depth_model_min_share`). When depth does, the model is depth alone.
    """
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
    inner = cv2.erode(filled, ellipse_kernel(3)) if area > 50 else filled
    inner &= cv2.bitwise_not(excluded)
    pixels = hsv[inner > 0]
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
    return Detection(contour, filled, (cx, cy), area, model)


def _background_sample_outside(background: Background, object_mask: np.ndarray) -> np.ndarray:
    """The background's HSV sample without the pixels the object now covers."""
    s = _BG_SAMPLE_STEP
    keep = background.hand_mask[::s, ::s] == 0
    outside = object_mask[::s, ::s][keep] == 0
    return background.hsv_sample[outside]


__all__ = ["FINGERS", "Background", "BackgroundBuilder", "Detection", "FingerObservation",
           "HandObservation", "HsvRange", "IndistinctColours", "ObjectModel", "ObjectObservation", "detect_object",
           "finger_observation", "hand_mask", "object_observation", "observe_hand_full", "split_hand"]
