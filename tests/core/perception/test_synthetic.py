from __future__ import annotations

import math

import numpy as np
import pytest

from vfgrasp_bt.core.perception.synthetic import (
    ObjectSpec,
    ObjectState,
    SyntheticScene,
    d405_intrinsics,
    squeeze_script,
)


def test_same_seed_same_frame_and_different_seed_differs():
    a = SyntheticScene(320, 180, seed=1).render(0.3, ObjectState(), index=2)
    b = SyntheticScene(320, 180, seed=1).render(0.3, ObjectState(), index=2)
    c = SyntheticScene(320, 180, seed=2).render(0.3, ObjectState(), index=2)
    assert np.array_equal(a.color_bgr, b.color_bgr) and np.array_equal(a.depth, b.depth)
    assert not np.array_equal(a.color_bgr, c.color_bgr)


@pytest.mark.parametrize("size", [(424, 240), (848, 480), (640, 480)])
def test_intrinsics_follow_the_resolution(size):
    k = d405_intrinsics(*size)
    assert (k.width, k.height) == size
    assert math.degrees(2 * math.atan(size[0] / 2 / k.fx)) == pytest.approx(87.0)


def test_object_area_and_depth_match_the_geometry(scene):
    state = ObjectState(z_m=0.13)
    frame, truth = scene.render_with_truth(0.0, state)
    k = scene.object_scale_px(state)
    expected = math.pi * scene.obj.half_width_m * k * scene.obj.half_height_m * k
    assert truth.object_mask.sum() == pytest.approx(expected, rel=0.02)
    depth_m = frame.depth[truth.object_mask] * frame.depth_scale_m
    assert np.median(depth_m) == pytest.approx(0.13, abs=0.0005)
    assert frame.color_bgr.shape == (240, 424, 3) and frame.depth.dtype == np.uint16


def test_fingers_close_along_x_and_left_is_on_the_left(scene):
    l0, r0 = scene.finger_rect_px("left", 0.0), scene.finger_rect_px("right", 0.0)
    l1, r1 = scene.finger_rect_px("left", 0.5), scene.finger_rect_px("right", 0.5)
    assert l0[2] <= scene.width / 2 <= r0[0]
    assert l1[0] > l0[0] and r1[0] < r0[0]
    assert l1[1:4:2] == l0[1:4:2]


def test_depth_holes_are_zeros():
    frame = SyntheticScene(320, 180, seed=1, depth_hole_share=0.05).render(0.0, ObjectState())
    share = float((frame.depth == 0).mean())
    assert 0.03 < share < 0.07


def test_contact_closure_touches_the_object():
    scene = SyntheticScene(424, 240, seed=0, color_noise=0,
                           obj=ObjectSpec(shape="box", half_width_m=0.015, half_height_m=0.01))
    state = ObjectState()
    c = scene.contact_closure(state)
    u, _ = scene.object_centre_px(state)
    half_px = 0.015 * scene.object_scale_px(state)
    right = scene.finger_rect_px("right", c)
    assert right[0] == pytest.approx(u + half_px, abs=1.0)


def test_squeeze_script_squashes_after_contact(scene):
    steps = squeeze_script(scene, 60, ObjectState(), start_closure=0.4, speed_per_frame=0.01)
    closures = [s.closure["left"] for s in steps]
    assert closures == sorted(closures)
    assert steps[0].object_state.squash == 0.0
    assert steps[-1].object_state.squash == pytest.approx(0.25)


def test_unknown_shape_is_rejected():
    with pytest.raises(ValueError, match="unknown object shape 'star'"):
        SyntheticScene(160, 120, obj=ObjectSpec(shape="star"))
