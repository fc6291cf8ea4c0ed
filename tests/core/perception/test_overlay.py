from __future__ import annotations

import numpy as np

from tests.core.perception.conftest import learn_model
from vfgrasp_bt.core.perception.overlay import BLUE, GREEN, MAGENTA, RED, draw_overlay
from vfgrasp_bt.core.perception.pipeline import Perceiver
from vfgrasp_bt.core.perception.synthetic import ObjectState
from vfgrasp_bt.core.perception.tracking import seed_points


def test_overlay_draws_hand_object_overlap_and_points(scene, settings):
    state = ObjectState()
    model = learn_model(scene, state)
    frame = scene.render(scene.contact_closure(state) + 0.03, state)
    before = frame.color_bgr.copy()
    obs = Perceiver(settings).observe(frame, model)
    pts = seed_points(obs.obj, 50, 0.0)
    img = draw_overlay(frame, obs, tracked_points=pts, text=["IfG2 1.0 px"])
    assert np.array_equal(frame.color_bgr, before)  # the frame itself is untouched
    assert img.shape == frame.color_bgr.shape and img.dtype == np.uint8

    def count(colour):
        return int(np.all(img == colour, axis=2).sum())
    assert count(MAGENTA) >= obs.contact.overlap_px("left") > 0
    assert count(RED) > 100 and count(BLUE) > 100 and count(GREEN) > 20
    x, y = (round(c) for c in obs.obj.contour.reshape(-1, 2)[0])
    assert tuple(img[y, x]) in (RED, MAGENTA)
