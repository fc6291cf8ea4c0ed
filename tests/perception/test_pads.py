"""The pads' gap from the image: exact on synthetic fingers of known geometry, sub-pixel on
antialiased edges, shape-independent, repeatable over the same rows."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from vfgrasp_bt.perception.pads import contact_rows, fit_edge, inner_edges, measure_pad_gap
from vfgrasp_bt.perception.synthetic import ObjectSpec, ObjectState, SyntheticScene, d405_intrinsics
from vfgrasp_bt.types import HAND_APPEARANCE, Frame

SS = 8  # supersampling factor of the antialiased scenes


def exact_gap_px(scene: SyntheticScene, closure: float) -> int:
    left, right = scene.finger_rect_px("left", closure), scene.finger_rect_px("right", closure)
    return right[0] - left[2]


def test_gap_is_exact_on_synthetic_fingers():
    scene = SyntheticScene(width=424, height=240, seed=1, color_noise=0, depth_noise_units=0)
    for closure in (0.2, 0.45, 0.7):
        frame = scene.render(closure)
        g = measure_pad_gap(frame, scene.intrinsics.ppx)
        assert g is not None
        assert g.gap_px == pytest.approx(exact_gap_px(scene, closure), abs=0.05)
        assert g.line_gap_px == pytest.approx(g.gap_px, abs=0.01)
        assert g.left.slope == pytest.approx(0.0, abs=1e-4) and g.stderr_px < 0.01
        # mm: the fingers' depth (0.135 m) and fx
        assert g.depth_m == pytest.approx(scene.hand_geometry.depth_m, abs=1e-3)
        mm_expected = exact_gap_px(scene, closure) * 0.135 * 1000.0 / scene.intrinsics.fx
        assert g.gap_mm == pytest.approx(mm_expected, rel=0.01)


def antialiased(scene_hi: SyntheticScene, closure: float | dict[str, float], state: ObjectState | None = None,
                shear_px: float = 0.0) -> Frame:
    """A high-resolution synthetic frame box-filtered down by SS: edges fall between pixels."""
    hi = scene_hi.render(closure, state)
    color = hi.color_bgr
    if shear_px:
        h = color.shape[0]
        m = np.float32([[1, shear_px * SS / h, 0], [0, 1, 0]])
        color = cv2.warpAffine(color, m, (color.shape[1], h), flags=cv2.INTER_NEAREST,
                               borderMode=cv2.BORDER_REPLICATE)
    w, h = scene_hi.width // SS, scene_hi.height // SS
    small = cv2.resize(color, (w, h), interpolation=cv2.INTER_AREA)
    depth = cv2.resize(hi.depth, (w, h), interpolation=cv2.INTER_NEAREST)
    return Frame(small, depth, hi.depth_scale_m, d405_intrinsics(w, h), 0.0, 0)


def test_gap_resolves_a_fraction_of_a_pixel_on_antialiased_edges():
    scene = SyntheticScene(width=424 * SS, height=240 * SS, seed=2, color_noise=0, depth_noise_units=0,
                           table_texture=0.0)
    closures = np.linspace(0.40, 0.41, 5)  # ~1.4 px of gap change in all, ~0.35 px per step
    for c in closures:
        g = measure_pad_gap(antialiased(scene, float(c)), 424 / 2)
        assert g is not None
        truth = exact_gap_px(scene, float(c)) / SS
        assert g.gap_px == pytest.approx(truth, abs=0.1)


def test_slanted_edges_average_the_pixel_grid_away():
    scene = SyntheticScene(width=424 * SS, height=240 * SS, seed=3, color_noise=0, depth_noise_units=0,
                           table_texture=0.0)
    # sheared fingers: the gap per row is unchanged, but each edge crosses pixel columns
    g0 = measure_pad_gap(antialiased(scene, 0.5, shear_px=6.0), 424 / 2)
    g1 = measure_pad_gap(antialiased(scene, 0.5 + 0.0025, shear_px=6.0), 424 / 2)
    assert g0 is not None and g1 is not None
    assert g0.left.slope == pytest.approx(6.0 / 240, abs=0.01)
    truth = (exact_gap_px(scene, 0.5) - exact_gap_px(scene, 0.5025)) / SS
    assert g0.gap_px - g1.gap_px == pytest.approx(truth, abs=0.08)


def test_the_object_between_the_pads_does_not_move_the_edges():
    spec = ObjectSpec(half_width_m=0.03, half_height_m=0.02)
    scene = SyntheticScene(width=424, height=240, seed=4, obj=spec, color_noise=0, depth_noise_units=0)
    state = ObjectState(squash=0.0)
    c = scene.contact_closure(state)
    frame, truth = scene.render_with_truth(c, state)
    rows = contact_rows(frame.color_bgr, truth.object_mask, scene.intrinsics.ppx)
    assert rows is not None
    g = measure_pad_gap(frame, scene.intrinsics.ppx, rows)
    assert g is not None
    # truth: the visible finger pixels (the object is drawn over the fingers where it bulges)
    left, right = truth.finger_masks["left"], truth.finger_masks["right"]
    visible = [np.flatnonzero(right[y]).min() - np.flatnonzero(left[y]).max() - 1 for y in range(*g.rows)]
    assert g.gap_px == pytest.approx(float(np.mean(visible)), abs=0.05)
    assert abs(g.gap_px - exact_gap_px(scene, c)) < 0.2
    # the contact rows are where the object touches both fingers: inside the object's rows
    ys = np.flatnonzero(truth.object_mask.any(axis=1))
    assert ys.min() <= rows[0] < rows[1] <= ys.max() + 1


def test_contact_rows_fall_back_to_the_fingertips():
    scene = SyntheticScene(width=424, height=240, seed=5)
    frame = scene.render(0.3)
    rows = contact_rows(frame.color_bgr, None, scene.intrinsics.ppx, bottom_share=0.25)
    _x0, y0, _x1, y1 = scene.finger_rect_px("left", 0.3)
    assert rows == (y1 - 1 - round(0.25 * (y1 - 1 - y0)), y1)


def test_no_gap_without_both_fingers():
    scene = SyntheticScene(width=424, height=240, seed=6, color_noise=0)
    frame = scene.render({"left": 0.3, "right": 0.3})
    right_only = frame.color_bgr.copy()
    right_only[:, : frame.color_bgr.shape[1] // 2] = (150, 160, 165)
    blank = Frame(right_only, frame.depth, frame.depth_scale_m, frame.intrinsics, 0.0, 0)
    assert measure_pad_gap(blank, scene.intrinsics.ppx) is None
    ys, _, _ = inner_edges(right_only, scene.intrinsics.ppx, hand=HAND_APPEARANCE)
    assert ys.size == 0


def test_edge_fit_rejects_a_stray_row():
    ys = np.arange(40)
    xs = 0.1 * ys + 50.0
    xs[7] += 12.0
    line = fit_edge(ys, xs)
    assert line.slope == pytest.approx(0.1, abs=1e-6) and line.rows == 39
    with pytest.raises(ValueError, match="at least 2 rows, got 1"):
        fit_edge(ys[:1], xs[:1])
