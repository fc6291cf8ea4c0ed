"""background: the empty scene averaged from frames; the object found in front of it with its colour
model (or depth model)."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from tests.core.perception.conftest import build_background
from vfgrasp_bt.core.errors import PerceptionError
from vfgrasp_bt.core.perception.background import BackgroundBuilder, detect_object
from vfgrasp_bt.core.perception.segmentation import object_observation, observe_hand_full
from vfgrasp_bt.core.perception.synthetic import ObjectSpec, ObjectState, SyntheticScene
from vfgrasp_bt.core.types import HAND_APPEARANCE


def _detect(scene, state, settings, bg_closure=0.0, closure=0.0):
    bg = build_background(scene, bg_closure)
    frame, truth = scene.render_with_truth(closure, state, index=20)
    return detect_object(bg, frame, settings), frame, truth


def _model_mask_iou(model, frame, truth, settings):
    hsv = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2HSV)
    h, w = frame.shape
    obs = object_observation(model.mask(hsv), (0, 0, w, h), settings)
    got = obs.full_mask(frame.shape) > 0
    return (got & truth.object_mask).sum() / (got | truth.object_mask).sum(), obs


def test_multi_coloured_object_gets_a_cluster_per_colour(scene, settings):
    state = ObjectState(angle_deg=10.0)
    det, frame, truth = _detect(scene, state, settings)
    assert det is not None
    hues = sorted((c.h_lo, c.h_hi) for c in det.model.clusters)
    assert len(hues) == 2
    orange, green = hues  # orange H ~ 15, green H ~ 57
    assert orange[0] <= 15 <= orange[1] and green[0] <= 57 <= green[1]
    assert det.area_px == pytest.approx(truth.object_mask.sum(), rel=0.03)
    iou, obs = _model_mask_iou(det.model, frame, truth, settings)
    assert iou > 0.97
    u, v = scene.object_centre_px(state)
    assert obs.centroid_px == pytest.approx((u, v), abs=0.5)


def test_red_object_across_the_hue_wrap_is_one_wrapping_cluster(settings):
    # hues 178 and 3 (OpenCV scale): one red that wraps through 179/0
    scene = SyntheticScene(424, 240, seed=4, obj=ObjectSpec(colors_bgr=((40, 30, 210), (20, 40, 210))))
    det, frame, truth = _detect(scene, ObjectState(), settings)
    assert det is not None
    (red,) = det.model.clusters
    assert red.wraps and red.h_lo > 170 and red.h_hi < 12
    assert len(red.intervals()) == 2
    iou, _ = _model_mask_iou(det.model, frame, truth, settings)
    assert iou > 0.97


def test_object_absent_is_none_not_an_error(scene, settings):
    bg = build_background(scene)
    assert detect_object(bg, scene.render(0.0, None, index=30), settings) is None


def test_object_coloured_like_the_hand_is_a_clear_error(settings):
    scene = SyntheticScene(424, 240, seed=4, obj=ObjectSpec(colors_bgr=(HAND_APPEARANCE.color_bgr,)))
    with pytest.raises(PerceptionError, match=r"coloured like the hand \(HSV \(95, 120, 50\)\.\.\(130, 255, 255\)\)"):
        _detect(scene, ObjectState(), settings)


def test_hand_moved_between_background_and_this_frame(scene, settings):
    state = ObjectState(x_m=0.004)
    det, _, truth = _detect(scene, state, settings, bg_closure=0.0, closure=0.35)
    assert det is not None
    # the region found is the object, not where the fingers were or are
    assert det.area_px == pytest.approx(truth.object_mask.sum(), rel=0.03)
    u, v = scene.object_centre_px(state)
    assert det.centroid_px == pytest.approx((u, v), abs=1.0)


def test_depth_holes_give_nan_free_results(settings):
    scene = SyntheticScene(424, 240, seed=6, depth_hole_share=0.08, obj=ObjectSpec(colors_bgr=((40, 140, 230),)))
    bg = build_background(scene)
    assert np.isfinite(bg.depth_m).all() and np.isfinite(bg.grey).all()
    det, frame, _ = _detect(scene, ObjectState(), settings)
    assert det is not None and math.isfinite(det.centroid_px[0]) and math.isfinite(det.area_px)
    hand = observe_hand_full(frame, settings)
    for f in hand.fingers.values():
        assert f.visible and all(math.isfinite(c) for c in f.centroid_px)


def test_background_averages_frames_and_rejects_other_sizes():
    scene = SyntheticScene(160, 120, seed=1, color_noise=6)
    builder = BackgroundBuilder()
    for i in range(4):
        builder.add(scene.render(0.0, None, index=i))
    bg = builder.build()
    assert bg.frame_count == 4 and bg.grey_noise > 0
    with pytest.raises(PerceptionError, match=r"^background frame 0 is 200x100 px, earlier frames are 160x120 px$"):
        builder.add(SyntheticScene(200, 100).render())
    with pytest.raises(PerceptionError, match="needs at least one frame"):
        BackgroundBuilder().build()


def _table_coloured_scene():
    """An object coloured like the table (white tofu on a grey table): only depth tells it apart."""
    table = (150, 160, 165)
    return SyntheticScene(424, 240, seed=5, table_bgr=table,
                          obj=ObjectSpec(shape="box", colors_bgr=(table,), texture_contrast=0.1))


def test_object_coloured_like_the_table_is_segmented_by_depth(settings):
    scene = _table_coloured_scene()
    det, frame, truth = _detect(scene, ObjectState(), settings)
    assert det is not None
    assert det.model.clusters == () and det.model.depth is not None
    assert str(det.model) == "depth: nearer than the empty scene by > 4 mm"
    hsv = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2HSV)
    h, w = frame.shape
    # without depth the model sees nothing; with it, the object
    assert not det.model.mask(hsv).any()
    obs = object_observation(det.model.mask(hsv, frame.depth_m()), (0, 0, w, h), settings)
    got = obs.full_mask(frame.shape) > 0
    iou = (got & truth.object_mask).sum() / (got | truth.object_mask).sum()
    assert iou > 0.9
    # the fingers are nearer than the table too, but they are not the object
    for finger in truth.finger_masks.values():
        assert (got & (finger > 0)).sum() < 0.01 * finger.sum()


def test_depth_model_is_refused_when_switched_off(settings):
    from dataclasses import replace
    scene = _table_coloured_scene()
    with pytest.raises(PerceptionError, match=r"can be told from the empty scene \(segmenting by depth is off"):
        _detect(scene, ObjectState(), replace(settings, depth_model_min_share=0.0))
