from __future__ import annotations

import pytest

from tests.core.perception.conftest import learn_model
from vfgrasp_bt.core.perception.naive import NaivePerceiver
from vfgrasp_bt.core.perception.pipeline import Perceiver
from vfgrasp_bt.core.perception.synthetic import ObjectState


def test_regions_follow_and_fall_back_when_the_object_jumps(scene, settings):
    state = ObjectState()
    model = learn_model(scene, state)
    roi, naive = Perceiver(settings), NaivePerceiver(settings)
    k = scene.object_scale_px(state)
    for i, s in enumerate([state, state.moved(dx_m=2 / k), state.moved(dx_m=60 / k, dy_m=30 / k), None, state]):
        frame = scene.render(0.1, s, index=i)
        a, b = roi.observe(frame, model), naive.observe(frame, model)
        assert (a.obj is None) == (b.obj is None) == (s is None)
        if s is not None:
            assert a.obj.centroid_px == pytest.approx(b.obj.centroid_px, abs=1e-9)
            assert a.obj.area_px == b.obj.area_px
            assert a.obj.centroid_px == pytest.approx(scene.object_centre_px(s), abs=0.3)
        for n in ("left", "right"):
            assert a.hand[n].centroid_px == pytest.approx(b.hand[n].centroid_px, abs=1e-9)


def test_finger_regions_follow_fingers_that_jump(scene, settings):
    perceiver, naive = Perceiver(settings), NaivePerceiver(settings)
    for i, c in enumerate([0.0, 0.02, 0.6, 0.1]):
        frame = scene.render(c, None, index=i)
        a, b = perceiver.observe(frame, None), naive.observe(frame, None)
        for n in ("left", "right"):
            assert a.hand[n].area_px == b.hand[n].area_px > 0
            assert a.hand[n].centroid_px == pytest.approx(b.hand[n].centroid_px, abs=1e-9)


def test_a_finger_out_of_view_is_not_visible(scene, settings):
    frame = scene.render(0.2, None)
    frame.color_bgr[:, scene.width // 2:] = (150, 160, 165)  # the right finger hidden
    hand = Perceiver(settings).observe(frame, None).hand
    assert hand["left"].visible and not hand["right"].visible
    assert hand.mean_centroid_px is None and hand.area_px == hand["left"].area_px
