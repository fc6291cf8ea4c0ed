from __future__ import annotations

import numpy as np
import pytest

from tests.core.perception.conftest import learn_model
from vfgrasp_bt.core.perception.pipeline import Perceiver
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.perception.synthetic import ObjectState
from vfgrasp_bt.core.perception.tracking import PointTracker, seed_points
from vfgrasp_bt.core.types import Frame


def _obs(scene, state, index=0, settings=None):
    model = learn_model(scene, state)
    return Perceiver(settings).observe(scene.render(0.2, state, index=index), model)


@pytest.mark.parametrize("count", [40, 300, 1000])
def test_seeds_the_requested_count_on_contour_and_inside(scene, count):
    obs = _obs(scene, ObjectState())
    pts = seed_points(obs.obj, count, 0.3)
    assert abs(len(pts) - count) <= 0.1 * count
    mask = obs.obj.full_mask((240, 424))
    assert (mask[np.rint(pts[:, 1]).astype(int), np.rint(pts[:, 0]).astype(int)] > 0).all()


def test_points_without_depth_drop_out_and_values_stay_finite(scene, settings):
    state = ObjectState()
    model = learn_model(scene, state)
    perceiver = Perceiver(settings)
    f0 = scene.render(0.2, state, index=1)
    tracker = PointTracker(settings)
    tracker.seed(f0, perceiver.observe(f0, model).obj)
    f1 = scene.render(0.2, state, index=2)
    blind = Frame(f1.color_bgr, np.zeros_like(f1.depth), f1.depth_scale_m, f1.intrinsics, 0.0, 2)
    step = tracker.step(blind, perceiver.observe(blind, model).obj)
    assert step.mean_displacement_mm is None and step.counted == 0
    assert len(step.points_px) > 0.9 * settings.track_points  # still tracked in the image
    assert np.isfinite(step.points_px).all()


def test_reseeds_when_too_few_points_remain(scene):
    settings = PerceptionSettings(track_points=100, reseed_share=0.5)
    state = ObjectState()
    model = learn_model(scene, state)
    perceiver = Perceiver(settings)
    tracker = PointTracker(settings)
    f0 = scene.render(0.2, state, index=1)
    tracker.seed(f0, perceiver.observe(f0, model).obj)
    k = scene.object_scale_px(state)
    jumped = state.moved(dx_m=90.0 / k)  # clear of where it was: the points are lost
    f1 = scene.render(0.2, jumped, index=2)
    step = tracker.step(f1, perceiver.observe(f1, model).obj)
    assert step.reseeded and step.lost > 50
    assert len(step.points_px) == pytest.approx(100, abs=10)
    u, _ = scene.object_centre_px(jumped)
    assert float(np.mean(step.points_px[:, 0])) == pytest.approx(u, abs=3.0)


def test_step_before_seed_is_an_error(settings):
    with pytest.raises(RuntimeError, match="step before seed"):
        PointTracker(settings).step(None, None)  # type: ignore[arg-type]
