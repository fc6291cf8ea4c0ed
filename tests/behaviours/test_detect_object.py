"""`detect_object`: largest difference contour -> colour model on the blackboard."""

from __future__ import annotations

from py_trees.common import Status

from behaviours.capture_background import CaptureBackground
from behaviours.detect_object import DetectObject
from behaviours.wait_for_object import WaitForObject
from drivers.mock_scene import MockObject
from tests.behaviours.conftest import Feed, make_bench
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.synthetic import ObjectSpec
from vfgrasp_bt.core.types import HAND_APPEARANCE


def _stages(detect, wait=True):
    stages = [CaptureBackground(name="bg", frames=2, settle_frames=0)]
    if wait:
        stages.append(WaitForObject(name="wait"))
    return [*stages, detect]


def test_learns_the_objects_colour():
    detect = DetectObject(name="detect")
    bench = make_bench(_stages(detect))
    assert bench.run(60) == Status.SUCCESS
    model = bench.get(K.OBJECT_MODEL)
    # the default synthetic object is orange, BGR (40, 140, 230): OpenCV hue ~ 14
    assert any(c.h_lo <= 14 <= c.h_hi for c in model.clusters), str(model)
    (event,) = bench.events("object_detected")
    assert event.snapshot
    assert abs(event.values["offset_px"]) < 3, "the item is centred between the fingers"


def test_fails_when_nothing_differs_from_the_background():
    detect = DetectObject(name="detect", attempts=3)
    bench = make_bench(_stages(detect, wait=False))
    assert bench.run(30) == Status.FAILURE
    assert detect.feedback_message == "no object found: nothing differs from the background"
    assert bench.ticks == 4, "two background frames (the first try shares the last), then two more tries"


def test_an_object_coloured_like_the_hand_is_refused_clearly():
    obj = MockObject(spec=ObjectSpec(colors_bgr=(HAND_APPEARANCE.color_bgr,)))
    detect = DetectObject(name="detect")
    stages = _stages(detect, wait=False)
    bench = make_bench([*stages[:-1], Feed(name="feed"), detect], obj)
    assert bench.run(30) == Status.FAILURE
    assert detect.feedback_message.startswith("object detection: a hand-coloured region of about")
    assert "cannot be told from it" in detect.feedback_message
