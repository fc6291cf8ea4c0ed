"""The gap between the two pads, measured in the image to a fraction of a pixel. Pure.

Method B needs the object's compression under a known force. Finger travel on an underactuated
hand mostly measures the fingers bending, and the object's width from depth does not resolve a
sub-millimetre squeeze; the pad faces, however, are seen by the camera. Per image row, each
finger's inner edge (its last hand pixel towards the other finger) is found in the hand's colour
mask and refined to a fraction of a pixel by the colour mix of the boundary pixels (a pixel half
covered by the hand has a colour half-way between the hand's and its neighbour's). A straight
line x = slope * y + intercept is fitted to each inner edge over the contact rows, and the gap is
the distance between the two lines at one reference row: many rows average the pixel grid away.
The gap in mm uses the depth of the pads next to their inner edges and the camera's fx.

`measure_pad_gap` returns a frozen `PadGap` (or None when the fingers are not both seen);
`contact_rows` picks the rows where the object touches both fingers, so that a probe can keep the
same rows and reference row for all its samples. `contact_gap` instead finds each pad's contact
band in every frame and takes the gap there (pads that tilt under load, an item that rides up).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from vfgrasp_bt.core.perception.segmentation import hand_mask
from vfgrasp_bt.core.types import HAND_APPEARANCE, Frame, HandAppearance


@dataclass(frozen=True)
class EdgeLine:
    """A finger's inner edge: x = slope * y + intercept (px), fitted over `rows` image rows."""

    slope: float
    intercept_px: float
    rows: int
    rms_px: float

    def x_at(self, y_px: float) -> float:
        return self.slope * y_px + self.intercept_px


class _Millimetres:
    """`gap_mm` from a gap in pixels and the scale at the pads' depth (None without depth)."""

    gap_px: float
    mm_per_px: float | None

    @property
    def gap_mm(self) -> float | None:
        return None if self.mm_per_px is None else self.gap_px * self.mm_per_px


@dataclass(frozen=True)
class PadGap(_Millimetres):
    """The distance between the pads' inner edges.

    `gap_px` is the mean over the rows used of the per-row distance between the sub-pixel inner
    edges (the pads' shape cancels, and so does the pixel grid over many rows); `stderr_px` is its
    standard error after the two fitted edge lines are taken off (what is left is noise, not
    shape). `line_gap_px` is the distance between the fitted lines at `row_px`. `mm_per_px`
    (from the pads' depth and fx) and `gap_mm` are None when the frame has no depth at the pads."""

    gap_px: float
    stderr_px: float
    line_gap_px: float
    row_px: float
    rows: tuple[int, int]
    left: EdgeLine
    right: EdgeLine
    depth_m: float | None
    mm_per_px: float | None


def _edge_subpixel(row_bgr: np.ndarray, x_last: int, step: int) -> float | None:
    """The inner edge of a finger whose last hand-mask pixel (towards the gap) is `x_last`;
    `step` is +1 when the gap lies to the right. The edge is where the hand's coverage ends:
    from the outer side of the pixel before x_last, plus the coverage of the three pixels
    x_last - 1 .. x_last + 1, each the projection of its colour onto the line from the colour
    beyond the edge (x_last + 2, + 3) to the hand's colour inside (x_last - 2 .. - 4): a pixel
    half covered by the hand is half-way along that line (linear colour mixing)."""
    w = row_bgr.shape[0]
    inner = [x_last - step * k for k in (2, 3, 4)]
    outer = [x_last + step * k for k in (2, 3)]
    if not all(0 <= x < w for x in inner + outer):
        return None
    hand_c = np.median(row_bgr[inner], axis=0)
    bg_c = np.median(row_bgr[outer], axis=0)
    axis = hand_c - bg_c
    norm2 = float(axis @ axis)
    if norm2 < 400.0:  # hand and surroundings closer than ~20 levels: no coverage to read
        return None
    px = row_bgr[[x_last - step, x_last, x_last + step]]
    t = (px - bg_c) @ axis / norm2
    residual = np.linalg.norm(px - bg_c - t[:, None] * axis[None, :], axis=1)
    # A pixel off the hand-to-outside colour line is not a mix of the two (e.g. table between
    # the pad and the object): it counts whole, as the hand mask says.
    binary = np.array([1.0, 1.0, 0.0])
    mixed = residual <= max(20.0, 0.15 * np.sqrt(norm2))
    cover = np.where(mixed, np.clip(t, 0.0, 1.0), binary)
    return (x_last - step * 1.5) + step * float(np.sum(cover))


def inner_edges(color_bgr: np.ndarray, split_x: float, rows: tuple[int, int] | None = None,
                hand: HandAppearance = HAND_APPEARANCE, mask: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Row indices and the sub-pixel inner-edge x of the left finger (left of `split_x`) and the
    right finger (right of it), for the rows in [rows[0], rows[1]) where both are seen."""
    h, w = color_bgr.shape[:2]
    if mask is None:
        mask = hand_mask(cv2.cvtColor(color_bgr, cv2.COLOR_BGR2HSV), hand)
    m = np.asarray(mask) > 0
    y0, y1 = (0, h) if rows is None else (max(0, int(rows[0])), min(h, int(rows[1])))
    split = round(min(max(split_x, 1.0), w - 1.0))
    colour = color_bgr[y0:y1].astype(np.float32)
    left_part, right_part = m[y0:y1, :split], m[y0:y1, split:]
    has_l, has_r = left_part.any(axis=1), right_part.any(axis=1)
    last_l = split - 1 - np.argmax(left_part[:, ::-1], axis=1)
    first_r = split + np.argmax(right_part, axis=1)
    ys, xl, xr = [], [], []
    for i in np.flatnonzero(has_l & has_r):
        row = colour[i]
        el = _edge_subpixel(row, int(last_l[i]), +1)
        er = _edge_subpixel(row, int(first_r[i]), -1)
        if el is None or er is None or er <= el:
            continue
        ys.append(y0 + int(i))
        xl.append(el)
        xr.append(er)
    return np.asarray(ys, dtype=int), np.asarray(xl, dtype=float), np.asarray(xr, dtype=float)


def fit_edge(ys: np.ndarray, xs: np.ndarray, reject_px: float = 1.5) -> EdgeLine:
    """Least-squares line x(y), refitted once without the points farther than `reject_px`
    (and 3 sigma) from the first fit (a stray blob, a row where the object hides the edge)."""
    if ys.size < 2:
        raise ValueError(f"an edge line needs at least 2 rows, got {ys.size}")
    y, x = ys.astype(float), xs.astype(float)
    keep = np.ones(y.shape, dtype=bool)
    for _ in range(2):
        a = np.vstack([y[keep], np.ones(int(keep.sum()))]).T
        (slope, icpt), *_ = np.linalg.lstsq(a, x[keep], rcond=None)
        res = x - (slope * y + icpt)
        sigma = float(np.sqrt(np.mean(res[keep] ** 2)))
        new = np.abs(res) <= max(reject_px, 3.0 * sigma)
        if new.sum() < 2 or np.array_equal(new, keep):
            break
        keep = new
    rms = float(np.sqrt(np.mean(res[keep] ** 2)))
    return EdgeLine(float(slope), float(icpt), int(keep.sum()), rms)


def contact_rows(color_bgr: np.ndarray, object_mask: np.ndarray | None, split_x: float,
                 touch_px: int = 3, bottom_share: float = 0.25, hand: HandAppearance = HAND_APPEARANCE
                 ) -> tuple[int, int] | None:
    """The rows to measure in: where object pixels lie within `touch_px` of both inner edges
    (the pads on the object), else (no object mask, or no such row) the lowest `bottom_share`
    of the rows where both fingers are seen (the fingertips). None when no row shows both."""
    ys, xl, xr = inner_edges(color_bgr, split_x, None, hand)
    if ys.size == 0:
        return None
    if object_mask is not None:
        tl, tr = _touching(np.asarray(object_mask) > 0, ys, xl, xr, touch_px)
        touching = ys[tl & tr]
        if touching.size >= 2:
            return (int(touching.min()), int(touching.max()) + 1)
    top, bottom = int(ys.min()), int(ys.max())
    start = bottom - round(bottom_share * (bottom - top))
    return (start, bottom + 1)


@dataclass(frozen=True)
class ContactGap(_Millimetres):
    """The pads' gap where each pad touches the item, in one frame.

    `left_rows` / `right_rows` are the rows where the item's pixels reach that pad's inner edge
    (its contact band in this frame); each edge line is fitted over its own band and taken at the
    band's middle row, and `gap_px` is the distance between the two. A pad that tilts about its
    contact leaves this gap unchanged, and a band that moves with the contact (an item riding up
    between converging pads) is followed, where a gap over fixed rows reads both as compression."""

    gap_px: float
    left_rows: tuple[int, int]
    right_rows: tuple[int, int]
    left: EdgeLine
    right: EdgeLine
    depth_m: float | None
    mm_per_px: float | None


def _touching(obj: np.ndarray, ys: np.ndarray, xl: np.ndarray, xr: np.ndarray, touch_px: int
              ) -> tuple[np.ndarray, np.ndarray]:
    """Per row: whether item pixels lie within `touch_px` of the left / right inner edge."""
    w = obj.shape[1]
    left, right = np.zeros(ys.shape, dtype=bool), np.zeros(ys.shape, dtype=bool)
    for i, (y, a, b) in enumerate(zip(ys, xl, xr, strict=True)):
        la, lb = int(np.clip(a, 0, w - 1)), int(np.clip(a + touch_px + 1, 0, w))
        ra, rb = int(np.clip(b - touch_px - 1, 0, w - 1)), int(np.clip(b, 0, w))
        left[i] = bool(obj[y, la:lb].any())
        right[i] = bool(obj[y, ra:rb + 1].any())
    return left, right


def contact_gap(frame: Frame, object_mask: np.ndarray, split_x: float, touch_px: int = 3, min_rows: int = 3,
                hand: HandAppearance = HAND_APPEARANCE, depth_px: int = 3) -> ContactGap | None:
    """The pads' gap at their contact bands in `frame` (see `ContactGap`): the rows are found
    again in every frame. None when either pad touches the item on fewer than `min_rows` rows."""
    ys, xl, xr = inner_edges(frame.color_bgr, split_x, None, hand)
    if ys.size == 0:
        return None
    tl, tr = _touching(np.asarray(object_mask) > 0, ys, xl, xr, touch_px)
    if tl.sum() < max(2, min_rows) or tr.sum() < max(2, min_rows):
        return None
    left, right = fit_edge(ys[tl], xl[tl]), fit_edge(ys[tr], xr[tr])
    gap = right.x_at(float(np.mean(ys[tr]))) - left.x_at(float(np.mean(ys[tl])))
    band = tl | tr
    depth_m = _pad_depth_m(frame, ys[band], xl[band], xr[band], depth_px)
    mm_per_px = None if depth_m is None else depth_m * 1000.0 / frame.intrinsics.fx
    return ContactGap(float(gap), (int(ys[tl].min()), int(ys[tl].max()) + 1),
                      (int(ys[tr].min()), int(ys[tr].max()) + 1), left, right, depth_m, mm_per_px)


def measure_pad_gap(frame: Frame, split_x: float, rows: tuple[int, int] | None = None,
                    row_px: float | None = None, hand: HandAppearance = HAND_APPEARANCE,
                    min_rows: int = 6, depth_px: int = 3) -> PadGap | None:
    """The pads' gap in `frame` over `rows` (all rows when None); the edge lines' gap is taken
    at `row_px` (the middle of the rows used when None). None when fewer than `min_rows` rows
    show both inner edges. Compare gaps of one probe over the same `rows`."""
    ys, xl, xr = inner_edges(frame.color_bgr, split_x, rows, hand)
    if ys.size < max(2, min_rows):
        return None
    left, right = fit_edge(ys, xl), fit_edge(ys, xr)
    y_ref = float(np.mean(ys)) if row_px is None else float(row_px)
    per_row = xr - xl
    detrended = per_row - (right.x_at(ys) - left.x_at(ys))
    stderr = float(np.std(detrended)) / np.sqrt(ys.size)
    depth_m = _pad_depth_m(frame, ys, xl, xr, depth_px)
    mm_per_px = None if depth_m is None else depth_m * 1000.0 / frame.intrinsics.fx
    used = (int(ys.min()), int(ys.max()) + 1)
    return PadGap(float(np.mean(per_row)), stderr, right.x_at(y_ref) - left.x_at(y_ref), y_ref, used,
                  left, right, depth_m, mm_per_px)


def _pad_depth_m(frame: Frame, ys: np.ndarray, xl: np.ndarray, xr: np.ndarray, depth_px: int) -> float | None:
    """Median depth of the pixels `depth_px` inside each inner edge (on the pads), metres."""
    h, w = frame.depth.shape
    values = []
    for y, a, b in zip(ys, xl, xr, strict=True):
        for x in (int(np.floor(a)) - depth_px, int(np.ceil(b)) + depth_px):
            if 0 <= x < w and 0 <= y < h and frame.depth[y, x] > 0:
                values.append(float(frame.depth[y, x]))
    if not values:
        return None
    return float(np.median(values)) * frame.depth_scale_m
