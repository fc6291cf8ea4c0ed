"""`capture_background`: settle, average N frames of the empty scene, write the model."""

from __future__ import annotations

import py_trees
from py_trees.common import Status

from behaviours.capture_background import CaptureBackground
from tests.behaviours.conftest import make_bench
from tests.behaviours.rooted import set_up_alone
from vfgrasp_bt.core import keys as K


def test_averages_the_requested_frames_after_settling():
    bench = make_bench([CaptureBackground(name="bg", frames=4, settle_frames=2)])
    statuses = [bench.tick() for _ in range(6)]
    assert statuses[:5] == [Status.RUNNING] * 5
    assert statuses[5] == Status.SUCCESS
    bg = bench.get(K.BACKGROUND)
    assert bg.frame_count == 4
    assert bg.hand_area_px > 0, "the open fingers are part of the background"
    (event,) = bench.events("background")
    assert event.values["frames"] == 4


def test_default_frame_count_comes_from_the_perception_settings():
    bench = make_bench([CaptureBackground(name="bg", settle_frames=0)])
    assert bench.run(20) == Status.SUCCESS
    assert bench.get(K.BACKGROUND).frame_count == 5  # PerceptionSettings default


def test_fails_without_a_frame():
    bg = CaptureBackground(name="bg")
    set_up_alone(bg)
    tree = py_trees.composites.Sequence("t", memory=True, children=[bg])
    tree.tick_once()
    assert bg.status == Status.FAILURE
    assert bg.feedback_message == "no camera frame on the blackboard"
