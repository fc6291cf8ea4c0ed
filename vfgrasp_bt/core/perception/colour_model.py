"""The object's colour model: HSV clusters learnt from its pixels (several hues, reds wrapping
around hue 0/180, one achromatic cluster), refused where they overlap the hand's range and dropped
where the empty scene matches them; the depth model stands in where no colour tells the object apart."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from vfgrasp_bt.core.errors import PerceptionError
from vfgrasp_bt.core.perception.depth_mask import DepthModel
from vfgrasp_bt.core.perception.geometry import Rect
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.types import HAND_APPEARANCE, HandAppearance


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
