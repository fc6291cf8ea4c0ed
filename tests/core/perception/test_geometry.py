from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from vfgrasp_bt.core.perception.colour_model import ObjectModel
from vfgrasp_bt.core.perception.geometry import (
    axis_angle_diff_deg,
    crop_to,
    deproject,
    object_depth_pixels,
    object_width_mm,
    orientation_pca,
    region_elongation,
    region_moments,
    sample_depth_m,
    wrap_axis_deg,
)
from vfgrasp_bt.core.perception.segmentation import object_observation
from vfgrasp_bt.core.perception.synthetic import ObjectSpec, ObjectState, SyntheticScene, d405_intrinsics
from vfgrasp_bt.core.types import Frame


def _ellipse_mask(angle_deg: float, size=(200, 300)) -> np.ndarray:
    m = np.zeros(size, np.uint8)
    cv2.ellipse(m, (150, 100), (80, 30), angle_deg, 0, 360, 255, -1)
    return m


def test_deproject_matches_the_scalar_form():
    k = d405_intrinsics(848, 480)
    uv = np.array([[10.0, 20.0], [423.5, 239.5], [800.2, 470.9]])
    z = np.array([0.1, 0.2, 0.35])
    got = deproject(uv, z, k)
    for (u, v), zz, p in zip(uv, z, got, strict=True):
        assert p == pytest.approx(k.deproject(u, v, zz))


@pytest.mark.parametrize("angle", [0.0, 15.6, 45.0, 89.0, -30.0])
def test_orientation_from_moments_and_pca(angle):
    m = _ellipse_mask(angle)
    area, cx, cy, theta = region_moments(m)
    assert (cx, cy) == pytest.approx((150, 100), abs=0.05)
    assert area == pytest.approx(math.pi * 80.5 * 30.5, rel=0.01)  # cv2.ellipse includes the rim
    assert axis_angle_diff_deg(theta, angle) == pytest.approx(0.0, abs=0.5)
    contours, _ = cv2.findContours(m, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    # contour PCA is the less accurate form (uneven contour sampling), as the method notes
    assert axis_angle_diff_deg(orientation_pca(contours[0]), angle) == pytest.approx(0.0, abs=2.0)


def test_axis_angles_unwrap_across_180_degrees():
    assert wrap_axis_deg(95.0) == -85.0
    assert wrap_axis_deg(-90.0) == 90.0
    assert axis_angle_diff_deg(-85.0, 85.0) == pytest.approx(10.0)
    assert axis_angle_diff_deg(85.0, -85.0) == pytest.approx(-10.0)
    assert axis_angle_diff_deg(10.0, 190.0) == pytest.approx(0.0)


@pytest.mark.parametrize("angle", [0.0, 37.0, -60.0])
def test_elongation_is_the_axis_ratio_whatever_the_turn(angle):
    assert region_elongation(_ellipse_mask(angle)) == pytest.approx(80.5 / 30.5, rel=0.02)


def test_a_disc_and_an_empty_mask_are_round():
    disc = np.zeros((100, 100), np.uint8)
    cv2.circle(disc, (50, 50), 30, 255, -1)
    assert region_elongation(disc) == pytest.approx(1.0, abs=0.01)
    assert region_elongation(np.zeros((10, 10), np.uint8)) == 1.0
    line = np.zeros((10, 10), np.uint8)
    line[5, 2:8] = 255
    assert region_elongation(line) == math.inf, "no width at all"


def test_empty_mask_has_zero_area():
    area, *_ = region_moments(np.zeros((10, 10), np.uint8))
    assert area == 0.0


def test_sample_depth_marks_holes_and_outside_as_invalid():
    k = d405_intrinsics(64, 48)
    depth = np.full((48, 64), 1300, np.uint16)
    depth[10, 10] = 0
    frame = Frame(np.zeros((48, 64, 3), np.uint8), depth, 1e-4, k, 0.0, 0)
    z, valid = sample_depth_m(frame, np.array([[10.2, 9.8], [5, 5], [-3, 5], [70, 5]]), 0.07, 1.0)
    assert valid.tolist() == [False, True, False, False]
    assert z.tolist() == [0.0, pytest.approx(0.13), 0.0, 0.0]
    assert np.isfinite(z).all()


def test_crop_to_fills_outside_with_zero():
    m = np.full((4, 4), 255, np.uint8)
    out = crop_to(m, (2, 2, 6, 6), (0, 0, 4, 4))
    assert out.tolist() == [[0] * 4, [0] * 4, [0, 0, 255, 255], [0, 0, 255, 255]]


@pytest.mark.parametrize("holes", [0.0, 0.1])
def test_object_width_along_the_closing_axis(holes):
    scene = SyntheticScene(848, 480, seed=2, depth_hole_share=holes,
                           obj=ObjectSpec(shape="box", half_width_m=0.02, half_height_m=0.01,
                                          colors_bgr=((40, 140, 230),)))
    frame, truth = scene.render_with_truth(0.0, ObjectState(z_m=0.14))
    hsv = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2HSV)
    model = ObjectModel.from_pixels(hsv[truth.object_mask], _settings())
    obs = object_observation(model.mask(hsv), (0, 0, 848, 480), _settings())
    width = object_width_mm(frame, obs)
    assert width == pytest.approx(40.0, abs=0.6)  # one pixel is 0.31 mm at 0.14 m


def test_object_width_without_depth_is_none():
    scene = SyntheticScene(424, 240, seed=2, obj=ObjectSpec(colors_bgr=((40, 140, 230),)))
    frame = scene.render(0.0, ObjectState())
    hsv = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2HSV)
    obs = object_observation(cv2.inRange(hsv, (10, 100, 50), (25, 255, 255)), (0, 0, 424, 240), _settings())
    blind = Frame(frame.color_bgr, np.zeros_like(frame.depth), 1e-4, frame.intrinsics, 0.0, 0)
    assert object_width_mm(blind, obs) is None


def _settings():
    from vfgrasp_bt.core.perception.settings import PerceptionSettings
    return PerceptionSettings()


def test_object_depth_pixels_keeps_the_mask_pixels_with_depth_in_frame_coordinates():
    scene = SyntheticScene(424, 240, seed=2, obj=ObjectSpec(colors_bgr=((40, 140, 230),)))
    frame = scene.render(0.0, ObjectState())
    hsv = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2HSV)
    obs = object_observation(cv2.inRange(hsv, (10, 100, 50), (25, 255, 255)), (0, 0, 424, 240), _settings())
    depth = frame.depth.copy()
    depth[:, :212] = 0   # the left half has no depth
    holed = Frame(frame.color_bgr, depth, frame.depth_scale_m, frame.intrinsics, 0.0, 0)
    uv, z = object_depth_pixels(holed, obs)
    assert len(uv) == len(z) > 0 and (uv[:, 0] >= 212).all() and (z > 0).all()
    full = obs.full_mask(frame.depth.shape)
    assert (full[uv[:, 1], uv[:, 0]] > 0).all()
    assert len(object_depth_pixels(Frame(frame.color_bgr, np.zeros_like(depth), 1e-4, frame.intrinsics, 0.0, 0),
                                   obs)[1]) == 0
