"""`wait_for_object`: request an item from the feeder and wait until it is seen, settled."""

from __future__ import annotations

from py_trees.common import Status

from behaviours.capture_background import CaptureBackground
from behaviours.wait_for_object import WaitForObject
from tests.behaviours.conftest import make_bench
from vfgrasp_bt.core import keys as K


def test_requests_an_item_and_succeeds_once_it_is_still():
    wait = WaitForObject(name="wait", stable_frames=3)
    bench = make_bench([CaptureBackground(name="bg", frames=2, settle_frames=0), wait])
    assert bench.run(40) == Status.SUCCESS
    assert bench.rig.feeder.requests == 1
    assert bench.get(K.OBJECT_PRESENT) is True
    (event,) = bench.events("object_present")
    assert event.values["area_px"] > 1000


def test_times_out_when_nothing_comes():
    wait = WaitForObject(name="wait", request=False, timeout_s=0.5)
    bench = make_bench([CaptureBackground(name="bg", frames=2, settle_frames=0), wait])
    assert bench.run(60) == Status.FAILURE
    assert bench.rig.feeder.requests == 0
    assert wait.feedback_message == "no settled object within 0.5 s"
    assert bench.get(K.OBJECT_PRESENT) is False
