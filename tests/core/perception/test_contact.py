from __future__ import annotations

import numpy as np
import pytest

from tests.core.perception.conftest import learn_model
from vfgrasp_bt.core.perception.pipeline import Perceiver
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.perception.synthetic import ObjectState


def _observe(scene, closure, state, settings):
    model = learn_model(scene, state, settings=settings)
    frame = scene.render(closure, state, index=40)
    return Perceiver(settings).observe(frame, model)


def test_no_contact_while_the_fingers_are_away(box_scene, settings):
    obs = _observe(box_scene, 0.2, ObjectState(), settings)
    assert obs.contact is not None and not obs.contact.any
    assert obs.contact.overlap_px("left") == 0 and obs.contact.overlap_px("right") == 0


@pytest.mark.parametrize("tolerance", [1, 2, 4])
def test_overlap_is_the_tolerance_band_along_the_touching_edge(box_scene, tolerance):
    """Box edge beside a finger edge: in every row the band reaches (tolerance - gap) object pixels."""
    settings = PerceptionSettings(contact_tolerance_px=tolerance)
    state = ObjectState()
    closure = box_scene.contact_closure(state)
    model = learn_model(box_scene, state, settings=settings)
    frame, truth = box_scene.render_with_truth(closure, state, index=40)
    obs = Perceiver(settings).observe(frame, model)
    obj = obs.obj.full_mask(frame.shape) > 0
    assert (obj & truth.object_mask).sum() / (obj | truth.object_mask).sum() > 0.97
    for name in ("left", "right"):
        finger = obs.hand[name].mask > 0  # the finger's region of interest is its half of the frame
        finger = np.pad(finger, ((0, 0), (obs.hand[name].roi[0], frame.shape[1] - obs.hand[name].roi[2])))
        expected = 0
        for r in np.flatnonzero(finger.any(axis=1) & obj.any(axis=1)):
            fx, ox = np.flatnonzero(finger[r]), np.flatnonzero(obj[r])
            gap = ox.min() - fx.max() - 1 if name == "left" else fx.min() - ox.max() - 1
            expected += max(0, tolerance - gap)
        # the elliptic band rounds off at the ends of the touching edge and reaches past them
        assert expected - 2 * tolerance <= obs.contact.overlap_px(name) <= expected + tolerance * (tolerance + 1)
        assert expected > 20 * tolerance
    assert obs.contact.all == (min(obs.contact.overlap_px(n) for n in ("left", "right")) > 12)


def test_contact_grows_as_the_fingers_press_in(scene, settings):
    state = ObjectState()
    c = scene.contact_closure(state)
    light = _observe(scene, c, state, settings).contact
    firm = _observe(scene, c + 0.04, state, settings).contact
    assert light.overlap_px("left") < firm.overlap_px("left")
    assert firm.all and firm["left"].in_contact


def test_no_object_no_contact(scene, settings):
    obs = Perceiver(settings).observe(scene.render(0.5, None), None)
    assert obs.contact is None and obs.obj is None
