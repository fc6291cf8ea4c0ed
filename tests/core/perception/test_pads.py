"""The pads' gap from the image: exact on synthetic fingers of known geometry, sub-pixel on
antialiased edges, shape-independent, repeatable over the same rows."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from vfgrasp_bt.core.perception.pads import contact_gap, contact_rows, fit_edge, inner_edges, measure_pad_gap
from vfgrasp_bt.core.perception.synthetic import ObjectSpec, ObjectState, SyntheticScene, d405_intrinsics
from vfgrasp_bt.core.types import HAND_APPEARANCE, Frame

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


def tilted_pads_frame(tilt_deg: float, contact_y: float = 150.0, gap_px: float = 60.0,
                      item_half_px: float | None = None, ss: int = 8) -> tuple[Frame, np.ndarray]:
    """Two pads (hand colour) on a grey background, each tilted by `tilt_deg` about its point at
    row `contact_y` (inner edges `gap_px` apart there), converging downwards, and a round item
    (its mask returned) tangent to both inner edges at that row. Antialiased."""
    w, h = 424, 240
    hi = np.full((h * ss, w * ss, 3), 128, np.uint8)
    cx, t = w / 2, np.tan(np.radians(tilt_deg))
    for side in (-1, 1):
        x_c = cx + side * gap_px / 2  # inner edge at the contact row
        def edge_x(y: float, x_c: float = x_c, side: int = side) -> float:
            return x_c - side * t * (y - contact_y)  # converging towards the bottom
        outer = side * 25.0
        pts = [(edge_x(60), 60), (edge_x(200), 200), (edge_x(200) + outer, 200), (edge_x(60) + outer, 60)]
        cv2.fillPoly(hi, [np.round(np.array(pts) * ss).astype(np.int32)], HAND_APPEARANCE.color_bgr)
    # the circle tangent to both inner edges at the contact row (its centre on their normals)
    r = (gap_px / 2 if item_half_px is None else item_half_px) * np.hypot(1.0, t)
    centre_y = contact_y - gap_px / 2 * t
    item_hi = np.zeros(hi.shape[:2], np.uint8)
    cv2.circle(item_hi, (round(cx * ss), round(centre_y * ss)), round(r * ss), 255, -1)
    keep_hand = (hi == np.array(HAND_APPEARANCE.color_bgr, np.uint8)).all(axis=2)
    hi[(item_hi > 0) & ~keep_hand] = (60, 160, 220)
    color = cv2.resize(hi, (w, h), interpolation=cv2.INTER_AREA)
    mask = (cv2.resize(item_hi, (w, h), interpolation=cv2.INTER_AREA) > 127).astype(np.uint8) * 255
    depth = np.full((h, w), 135, np.uint16)  # 0.135 m at 1 mm per unit
    return Frame(color, depth, 0.001, d405_intrinsics(w, h), 0.0, 0), mask


def test_contact_gap_is_taken_where_the_item_touches_each_pad():
    frame, mask = tilted_pads_frame(tilt_deg=0.0)
    g = contact_gap(frame, mask, 212.0)
    assert g is not None
    assert g.gap_px == pytest.approx(60.0, abs=0.6)  # the rasterised polygons: within a pixel
    # the bands lie around the contact row, on both pads
    for rows in (g.left_rows, g.right_rows):
        assert rows[0] < 150 < rows[1] and rows[1] - rows[0] < 60
    assert g.mm_per_px == pytest.approx(0.135 * 1000.0 / frame.intrinsics.fx)


def test_contact_gap_ignores_pads_tilting_about_the_contact():
    # the pads turn about their contact under load (a rigid item): over fixed rows below the
    # contact the gap shrinks, at the contact it does not
    frames = [tilted_pads_frame(tilt_deg=a) for a in (20.0, 16.0)]
    fixed = (160, 200)
    fixed_gaps = [measure_pad_gap(f, 212.0, fixed) for f, _ in frames]
    at_contact = [contact_gap(f, m, 212.0) for f, m in frames]
    assert all(g is not None for g in fixed_gaps + at_contact)
    fixed_change = abs(fixed_gaps[1].gap_px - fixed_gaps[0].gap_px)  # type: ignore[union-attr]
    contact_change = abs(at_contact[1].gap_px - at_contact[0].gap_px)  # type: ignore[union-attr]
    assert fixed_change > 4.0  # ~1.4 mm at 0.3 mm per px: what a rigid item read as compression
    assert contact_change < 0.5 and contact_change < 0.1 * fixed_change


def test_contact_gap_follows_a_contact_that_moves():
    # an item riding up between the pads: the contact row moves, the gap there is what counts
    a, ma = tilted_pads_frame(tilt_deg=15.0, contact_y=150.0)
    b, mb = tilted_pads_frame(tilt_deg=15.0, contact_y=140.0)
    ga, gb = contact_gap(a, ma, 212.0), contact_gap(b, mb, 212.0)
    assert ga is not None and gb is not None
    assert gb.gap_px == pytest.approx(ga.gap_px, abs=0.3)
    assert gb.left_rows[0] < ga.left_rows[0]


def test_no_contact_gap_when_a_pad_does_not_touch_the_item():
    frame, mask = tilted_pads_frame(tilt_deg=0.0, item_half_px=20.0)  # the item is 10 px off each pad
    assert contact_gap(frame, mask, 212.0) is None
