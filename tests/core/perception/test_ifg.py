from __future__ import annotations

import math

import numpy as np
import pytest

from tests.core.perception.conftest import learn_model
from vfgrasp_bt.core.perception.ifg import (
    INDEX_NAMES,
    GraspIndexMonitor,
    IfGThresholds,
    IfGValues,
    grasp_decision,
    threshold_values,
)
from vfgrasp_bt.core.perception.pipeline import Perceiver
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.perception.synthetic import ObjectState
from vfgrasp_bt.core.types import PerFinger

# thresholds for the monitor tests: values of the right scale, not tuned for any food
THRESHOLDS = IfGThresholds(ifg1=2.0, ifg2=6.0, ifg3=0.8, ifg4=0.15)


class Squeeze:
    """Start the monitor on one rendered state, then feed further states."""

    def __init__(self, scene, state, closure=0.2, settings=None, thresholds=None, signed=False):
        self.scene = scene
        self.settings = settings or PerceptionSettings()
        self.model = learn_model(scene, state, settings=self.settings)
        self.perceiver = Perceiver(self.settings)
        self.monitor = GraspIndexMonitor(thresholds or THRESHOLDS, self.settings, signed_ifg2=signed)
        self.index = 100
        frame = scene.render(closure, state, index=self.index)
        self.first = self.perceiver.observe(frame, self.model)
        self.monitor.start(frame, self.first)

    def step(self, closure, state):
        self.index += 1
        frame = self.scene.render(closure, state, index=self.index)
        obs = self.perceiver.observe(frame, self.model)
        return self.monitor.update(frame, obs), obs


@pytest.mark.parametrize(("dx_px", "dy_px"), [(3.0, -3.0), (4.0, 2.0), (-1.5, 0.0)])
def test_ifg2_known_translation(scene, dx_px, dy_px):
    state = ObjectState()
    k = scene.object_scale_px(state)
    moved = state.moved(dx_m=dx_px / k, dy_m=dy_px / k)
    euclid = Squeeze(scene, state).step(0.2, moved)[0]
    signed = Squeeze(scene, state, signed=True).step(0.2, moved)[0]
    # rasterising the moved outline (nearest pixel) moves the centroid by up to ~0.15 px
    assert euclid.ifg2 == pytest.approx(math.hypot(dx_px, dy_px), abs=0.2)
    assert signed.ifg2 == pytest.approx(-(dx_px + dy_px), abs=0.2)  # (x0 - xt) + (y0 - yt)
    assert euclid.satisfied[1] == (math.hypot(dx_px, dy_px) > 6.0)


def test_ifg2_satisfied_above_threshold(scene):
    state = ObjectState()
    k = scene.object_scale_px(state)
    values = Squeeze(scene, state).step(0.2, state.moved(dx_m=8.0 / k))[0]
    assert values.satisfied[1] and values.fired == "ifg2"


@pytest.mark.parametrize(("c0", "c1"), [(0.1, 0.15), (0.2, 0.22), (0.3, 0.3)])
def test_ifg1_known_finger_motion(scene, c0, c1):
    state = ObjectState()
    values = Squeeze(scene, state, closure=c0).step(c1, state)[0]
    expected = 0.0
    for name in ("left", "right"):
        a, b = scene.finger_rect_px(name, c0), scene.finger_rect_px(name, c1)
        expected += ((a[0] + a[2]) / 2 - (b[0] + b[2]) / 2) ** 2  # rectangles: centroid = centre
    assert values.ifg1 == pytest.approx(expected, abs=1e-9)


def test_ifg1_counts_as_stopped_only_after_warmup_and_a_window(scene):
    settings = PerceptionSettings(ifg1_warmup_frames=2, ifg1_window_frames=3)
    state = ObjectState()
    sq = Squeeze(scene, state, closure=0.2, settings=settings)
    closures = [0.2, 0.2, 0.2, 0.2, 0.25, 0.25, 0.25, 0.25]
    got = [sq.step(c, state)[0].satisfied[0] for c in closures]
    # frames 1-2 warm-up; from frame 3 the last 3 values are below; a move resets the window
    assert got == [False, False, True, True, False, False, False, True]


def test_ifg3_known_3d_displacement_of_a_textured_surface(box_scene):
    """A flat textured box translated by D in 3D: every point moves by |D| (tolerance 0.1 mm)."""
    state = ObjectState(z_m=0.13)
    d_mm = np.array([0.6, -0.4, 0.8])
    sq = Squeeze(box_scene, state, closure=0.1)
    values, _ = sq.step(0.1, state.moved(*(d_mm / 1000.0)))
    assert values.tracked_points >= 0.9 * sq.settings.track_points
    assert values.ifg3 == pytest.approx(float(np.linalg.norm(d_mm)), abs=0.1)
    still, _ = sq.step(0.1, state.moved(*(d_mm / 1000.0)))
    assert still.ifg3 == pytest.approx(0.0, abs=0.05)


def test_ifg3_can_be_told_not_to_count_in_a_frame_where_the_fingers_jump(box_scene):
    """The same 1 mm move of the item reads as IfG3 while the hand is still; with `ifg3_hand_still_px2`
    set, not while the fingers jump (a grip relaxing carries the whole item along: no deformation)."""
    state = ObjectState(z_m=0.13)
    moved = state.moved(dz_m=0.001)
    still = Squeeze(box_scene, state, closure=0.1, thresholds=THRESHOLDS).step(0.1, moved)[0]
    assert still.ifg3 == pytest.approx(1.0, abs=0.1) and still.fired == "ifg3"
    still_only = PerceptionSettings(ifg3_hand_still_px2=1.0)
    jumped = Squeeze(box_scene, state, closure=0.1, settings=still_only, thresholds=THRESHOLDS).step(0.13, moved)[0]
    assert jumped.ifg1 > 1.0 and jumped.ifg3 == pytest.approx(1.0, abs=0.15)
    assert not jumped.satisfied[2] and jumped.fired is None
    counted = Squeeze(box_scene, state, closure=0.1, thresholds=THRESHOLDS).step(0.13, moved)[0]
    assert counted.satisfied[2], "by default IfG3 counts in every frame"


def test_ifg4_known_occluded_area(box_scene):
    """The box slides over the right finger: IfG4 = hidden finger area / object area at the start."""
    state = ObjectState()
    sq = Squeeze(box_scene, state, closure=0.3)
    k = box_scene.object_scale_px(state)
    right = box_scene.finger_rect_px("right", 0.3)
    u, _ = box_scene.object_centre_px(state)
    shift_px = right[0] + 12 - (u + box_scene.obj.half_width_m * k)  # 12 px over the finger
    moved = state.moved(dx_m=shift_px / k)
    values, _ = sq.step(0.3, moved)
    _, truth = box_scene.render_with_truth(0.3, moved)
    _, truth0 = box_scene.render_with_truth(0.3, state)
    hidden = sum(int(truth0.finger_masks[n].sum() - truth.finger_masks[n].sum()) for n in ("left", "right"))
    assert hidden > 0
    assert values.ifg4 == pytest.approx(hidden / truth0.object_mask.sum(), rel=0.03)


def test_first_satisfied_index_fires_in_order(scene):
    state = ObjectState()
    k = scene.object_scale_px(state)
    th = IfGThresholds(ifg1=0.0, ifg2=1.0, ifg3=1000.0, ifg4=1000.0)
    values, _ = Squeeze(scene, state, thresholds=th).step(0.2, state.moved(dx_m=3.0 / k))
    assert values.satisfied == (False, True, False, False) and values.fired == "ifg2"
    assert values.thresholds is th
    assert list(values.computed()) == [n for n in INDEX_NAMES if getattr(values, n) is not None]


def test_update_before_start_and_start_without_object_are_errors(scene, settings):
    monitor = GraspIndexMonitor(THRESHOLDS, settings)
    frame = scene.render(0.2, None)
    obs = Perceiver(settings).observe(frame, None)
    with pytest.raises(RuntimeError, match="update before start"):
        monitor.update(frame, obs)
    with pytest.raises(ValueError, match="need the object in the first squeeze frame"):
        monitor.start(frame, obs)


def test_the_decision_names_the_fired_index_its_value_threshold_and_the_held_closure():
    th = IfGThresholds(ifg1=2.0, ifg2=6.0, ifg3=0.8, ifg4=0.15)
    values = IfGValues(3.0, 1.5, 0.9, None, (False, False, True, False), "ifg3", th, frames=12)
    closure = {"left": 0.41, "right": 0.43}
    decision = grasp_decision(values, closure)
    assert decision is not None
    assert (decision.index, decision.value, decision.threshold, decision.frames) == ("ifg3", 0.9, 0.8, 12)
    assert decision.thresholds is th
    assert isinstance(decision.closure, PerFinger) and decision.closure == closure
    closure["left"] = 0.9
    assert decision.closure["left"] == 0.41, "the decision keeps the closure it was made at"
    assert values.computed() == {"ifg1": 3.0, "ifg2": 1.5, "ifg3": 0.9}


def test_no_decision_while_no_index_fired():
    values = IfGValues(3.0, 1.5, None, None, (False, False, False, False), None, THRESHOLDS)
    assert grasp_decision(values, {"left": 0.3, "right": 0.3}) is None


def test_threshold_values_by_name_in_index_order():
    got = threshold_values(IfGThresholds(ifg1=1, ifg2=2.5, ifg3=0.5, ifg4=0.2))
    assert got == {"ifg1": 1.0, "ifg2": 2.5, "ifg3": 0.5, "ifg4": 0.2} and list(got) == list(INDEX_NAMES)
    assert all(type(v) is float for v in got.values())
