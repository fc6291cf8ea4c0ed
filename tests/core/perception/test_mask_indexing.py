"""Property tests of the helpers that index a region's mask by pixel coordinates: random masks,
frame sizes and regions that reach the frame's borders, points on and off the mask."""

from __future__ import annotations

import numpy as np
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from vfgrasp_bt.core.perception.contact import finger_overlap_px
from vfgrasp_bt.core.perception.geometry import crop_to, mask_at, object_width_mm
from vfgrasp_bt.core.perception.item_position import along_mm
from vfgrasp_bt.core.perception.pipeline import _touches_inner_border
from vfgrasp_bt.core.perception.segmentation import ObjectObservation, finger_observation, object_observation
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.perception.tracking import mask_kernel, on_object, seed_points
from vfgrasp_bt.core.perception.turn import object_mask
from vfgrasp_bt.core.types import Frame, Intrinsics

SETTINGS = PerceptionSettings(min_object_area_px=1.0, morph_kernel_px=1, min_finger_area_px=1.0)
_EDGE_MASK = np.array([[255, 0, 0, 0], [0, 255, 0, 0], [255, 0, 0, 255], [0, 0, 0, 0], [0, 255, 255, 255],
                       [0, 255, 0, 255], [255, 255, 255, 0]], np.uint8)


@st.composite
def regions(draw: st.DrawFn) -> tuple[int, int, tuple[int, int, int, int], np.ndarray]:
    """A frame size, a region inside it (often flush with a border) and a random mask over the region:
    noise, a block filling the region to its edges, or a block flush with one corner."""
    w, h = draw(st.integers(4, 72)), draw(st.integers(4, 72))
    x0 = draw(st.sampled_from([0, draw(st.integers(0, w - 1))]))
    y0 = draw(st.sampled_from([0, draw(st.integers(0, h - 1))]))
    x1 = draw(st.sampled_from([w, draw(st.integers(x0 + 1, w))]))
    y1 = draw(st.sampled_from([h, draw(st.integers(y0 + 1, h))]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = draw(st.sampled_from(["noise", "full", "corner"]))
    mh, mw = y1 - y0, x1 - x0
    if kind == "noise":
        mask = (rng.random((mh, mw)) < draw(st.floats(0.05, 1.0))).astype(np.uint8) * 255
    elif kind == "full":
        mask = np.full((mh, mw), 255, np.uint8)
    else:
        mask = np.zeros((mh, mw), np.uint8)
        mask[mh - draw(st.integers(1, mh)):, mw - draw(st.integers(1, mw)):] = 255
    return w, h, (x0, y0, x1, y1), mask


@st.composite
def seen(draw: st.DrawFn) -> tuple[int, int, tuple[int, int, int, int], np.ndarray, ObjectObservation]:
    """A region (`regions`) whose mask makes an object observation, and that observation (a mask too
    thin or small for one is drawn again)."""
    w, h, roi, mask = draw(regions())
    obj = object_observation(mask, roi, SETTINGS)
    assume(obj is not None)
    return w, h, roi, mask, obj


def _frame(w: int, h: int, seed: int) -> Frame:
    rng = np.random.default_rng(seed)
    colour = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    depth = rng.integers(0, 3000, (h, w)).astype(np.uint16)  # zeros among them: no measurement
    return Frame(colour, depth, 1e-4, Intrinsics(w, h, 60.0, 60.0, w / 2, h / 2), 0.0, 0)


def _points(w: int, h: int, seed: int, n: int = 60) -> np.ndarray:
    """Points over the frame and past its edges, some exactly half a pixel from one, and a NaN."""
    rng = np.random.default_rng(seed)
    pts = rng.uniform([-3.0, -3.0], [w + 3.0, h + 3.0], (n, 2))
    pts[: n // 4] = np.rint(pts[: n // 4]) + 0.5
    pts[-1] = np.nan
    return pts


def _brute(mask: np.ndarray, origin: tuple[int, int], pts: np.ndarray) -> np.ndarray:
    out = []
    for x, y in pts:
        if not (np.isfinite(x) and np.isfinite(y)):
            out.append(False)
            continue
        u, v = int(np.rint(x)) - origin[0], int(np.rint(y)) - origin[1]
        out.append(0 <= v < mask.shape[0] and 0 <= u < mask.shape[1] and bool(mask[v, u] > 0))
    return np.array(out, bool)


@settings(max_examples=150, deadline=None)
@given(seen(), st.integers(1, 600), st.floats(0.0, 1.0))
@example(  # interior grid points a hair from a pixel's edge: tested on the mask in float64, returned in float32
    (4, 7, (0, 0, 4, 7), _EDGE_MASK, object_observation(_EDGE_MASK, (0, 0, 4, 7), SETTINGS)), 233, 1.0)
def test_seed_points_lie_on_the_mask_and_never_exceed_the_count(case, count, share):
    obj = case[-1]
    pts = seed_points(obj, count, share)
    assert pts.ndim == 2 and pts.shape[1] == 2
    assert len(pts) <= count
    assert mask_at(obj.mask, obj.roi[:2], pts).all()


@settings(max_examples=150, deadline=None)
@given(seen(), st.integers(0, 2**16))
def test_mask_at_and_on_object_match_a_pixel_by_pixel_lookup(case, seed):
    w, h, roi, _, obj = case
    pts = _points(w, h, seed)
    expected = _brute(obj.mask, roi[:2], pts)
    assert (mask_at(obj.mask, roi[:2], pts) == expected).all()
    assert (on_object(obj, pts) == expected).all()
    grown = on_object(obj, pts, mask_kernel(PerceptionSettings(track_mask_tolerance_px=2)))
    assert (grown | ~expected).all()  # a grown mask keeps every point the mask has


@settings(max_examples=100, deadline=None)
@given(seen(), st.integers(0, 2**16))
def test_frame_sized_masks_crops_and_border_checks_stay_in_bounds(case, seed):
    w, h, roi, _, obj = case
    frame = _frame(w, h, seed)
    full = object_mask(frame, obj)
    assert full.shape == (h, w)
    assert int(np.count_nonzero(full)) == int(np.count_nonzero(obj.mask))
    rng = np.random.default_rng(seed)
    tx0, ty0 = int(rng.integers(-5, w)), int(rng.integers(-5, h))
    target = (tx0, ty0, tx0 + int(rng.integers(1, w + 5)), ty0 + int(rng.integers(1, h + 5)))
    crop = crop_to(obj.mask, roi, target)
    assert crop.shape == (target[3] - target[1], target[2] - target[0])
    assert int(np.count_nonzero(crop)) <= int(np.count_nonzero(obj.mask))
    assert isinstance(_touches_inner_border(obj.mask, roi, (0, 0, w, h)), bool)


@settings(max_examples=100, deadline=None)
@given(seen(), st.integers(0, 2**16))
def test_depth_and_contact_measures_on_any_region_are_finite_or_absent(case, seed):
    w, h, roi, mask, obj = case
    frame = _frame(w, h, seed)
    width = object_width_mm(frame, obj)
    assert width is None or (np.isfinite(width) and width >= 0)
    assert np.isfinite(along_mm(frame, obj, 3.0))
    finger = finger_observation("left", mask, roi, SETTINGS)
    overlap = finger_overlap_px(finger, obj, 2, w, h)
    assert 0 <= overlap <= w * h
