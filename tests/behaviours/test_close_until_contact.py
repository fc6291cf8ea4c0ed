"""`close_until_contact`: both fingers close; each stops at its own contact; clear failures."""

from __future__ import annotations

from py_trees.common import Status

from behaviours.capture_background import CaptureBackground
from behaviours.close_until_contact import CloseUntilContact
from behaviours.detect_object import DetectObject
from behaviours.wait_for_object import WaitForObject
from drivers.mock_scene import MockObject
from vfgrasp_bt import keys as K
from vfgrasp_bt.perception.synthetic import ObjectState

from .conftest import make_bench


def _prepare():
    return [CaptureBackground(name="bg", frames=2, settle_frames=0), WaitForObject(name="wait"),
            DetectObject(name="detect")]


def test_each_finger_stops_at_its_own_contact():
    close = CloseUntilContact(name="close", stall_frames=0)
    # off-centre to the right: the right finger reaches the object first
    bench = make_bench([*_prepare(), close], MockObject(start=ObjectState(x_m=0.006)))
    assert bench.run(200) == Status.SUCCESS
    touched = bench.get(K.CONTACT_CLOSURE)
    assert touched["right"] < touched["left"] - 0.03, touched
    events = bench.events("contact")
    assert [e.values["finger"] for e in events] == ["right", "left"]
    assert all(e.snapshot and e.values["overlap_px"] > 12 for e in events)
    # the stopped finger was held where it touched, not closed on
    assert abs(bench.rig.hand.target["right"] - touched["right"]) < 1e-9


def test_stall_confirmation_waits_for_the_finger_to_stop():
    # the blackboard is global: run one bench to the end, then the other
    vision = make_bench([*_prepare(), CloseUntilContact(name="close", stall_frames=0)])
    assert vision.run(300) == Status.SUCCESS
    v = vision.get(K.CONTACT_CLOSURE)
    stalled = make_bench([*_prepare(), CloseUntilContact(name="close", stall_frames=3)])
    assert stalled.run(300) == Status.SUCCESS
    s = stalled.get(K.CONTACT_CLOSURE)
    # the mock object is soft: fingers keep moving after the first overlap, until it is squashed
    assert s["left"] > v["left"] + 0.02, (v, s)


def test_fails_at_the_closure_limit_without_contact():
    close = CloseUntilContact(name="close", max_closure=0.8)
    # the item lies below the fingertips: seen, but never between the fingers
    bench = make_bench([*_prepare(), close], MockObject(start=ObjectState(y_m=0.05)))
    assert bench.run(300) == Status.FAILURE
    assert close.feedback_message.endswith("finger reached closure 0.79 (limit 0.8) without contact")


def test_fails_on_timeout():
    close = CloseUntilContact(name="close", speed=0.05, timeout_s=0.5)
    bench = make_bench([*_prepare(), close])
    assert bench.run(300) == Status.FAILURE
    assert close.feedback_message == "no contact for left, right within 0.5 s"
