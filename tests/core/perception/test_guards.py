from __future__ import annotations

import math

import pytest

from tests.core.perception.conftest import learn_model
from vfgrasp_bt.core.perception.geometry import wrap_axis_deg
from vfgrasp_bt.core.perception.guards import DropGuard, RotationGuard
from vfgrasp_bt.core.perception.pipeline import Perceiver
from vfgrasp_bt.core.perception.synthetic import ObjectSpec, ObjectState, SyntheticScene


@pytest.fixture(scope="module")
def long_scene() -> SyntheticScene:
    """An elongated ellipse (3:1) so its principal axis is well defined."""
    return SyntheticScene(424, 240, seed=8, obj=ObjectSpec(half_width_m=0.021, half_height_m=0.007,
                                                           colors_bgr=((40, 140, 230), (60, 190, 70))))


def _observer(scene, state, closure=0.2):
    model = learn_model(scene, state)
    perceiver = Perceiver()
    counter = iter(range(50, 10_000))

    def observe(s, c=closure):
        return perceiver.observe(scene.render(c, s, index=next(counter)), model)
    return observe


def test_drop_guard_reads_the_distance_change_and_rebaselines(scene):
    state = ObjectState()
    observe = _observer(scene, state)
    first = observe(state)
    guard = DropGuard(threshold_px=5.0)
    guard.start(first)
    k = scene.object_scale_px(state)
    mid = first.hand.mean_centroid_px
    u, v = scene.object_centre_px(state)
    small = guard.update(observe(state.moved(dy_m=3.0 / k)))
    expected = math.hypot(u - mid[0], v + 3.0 - mid[1]) - math.hypot(u - mid[0], v - mid[1])
    assert small.value == pytest.approx(expected, abs=0.15) and not small.detected
    slid = state.moved(dy_m=9.0 / k)
    big = guard.update(observe(slid))
    expected = math.hypot(u - mid[0], v + 9.0 - mid[1]) - math.hypot(u - mid[0], v - mid[1])
    assert big.value == pytest.approx(expected, abs=0.15) and big.detected
    # re-baselined: the same position again reads no change
    again = guard.update(observe(slid))
    assert again.value == pytest.approx(0.0, abs=0.05) and not again.detected


def test_drop_guard_reports_a_lost_object(scene):
    state = ObjectState()
    observe = _observer(scene, state)
    guard = DropGuard(threshold_px=5.0)
    guard.start(observe(state))
    reading = guard.update(observe(None))
    assert reading.detected and reading.lost and reading.value is None


@pytest.mark.parametrize(("a0", "a1"), [(10.0, 25.0), (85.0, 95.0), (-80.0, 95.0), (100.0, 84.0),
                                        (0.0, 6.5), (170.0, 190.0)])
def test_rotation_guard_known_rotation_within_one_degree(long_scene, a0, a1):
    observe = _observer(long_scene, ObjectState(angle_deg=a0))
    guard = RotationGuard(threshold_deg=8.0)
    guard.start(observe(ObjectState(angle_deg=a0)))
    reading = guard.update(observe(ObjectState(angle_deg=a1)))
    expected = wrap_axis_deg(a1 - a0)
    assert reading.value == pytest.approx(expected, abs=1.0)
    assert reading.detected == (abs(expected) > 8.0)


def test_rotation_guard_pca_option_and_rebaseline(long_scene):
    observe = _observer(long_scene, ObjectState(angle_deg=80.0))
    guard = RotationGuard(threshold_deg=8.0, method="pca")
    guard.start(observe(ObjectState(angle_deg=80.0)))
    turned = guard.update(observe(ObjectState(angle_deg=100.0)))
    assert turned.value == pytest.approx(20.0, abs=2.0) and turned.detected
    same = guard.update(observe(ObjectState(angle_deg=100.0)))
    assert same.value == pytest.approx(0.0, abs=0.5) and not same.detected


def test_rotation_guard_rejects_an_unknown_method():
    with pytest.raises(ValueError, match="unknown orientation method 'svd' \\(expected moments or pca\\)"):
        RotationGuard(5.0, method="svd")
