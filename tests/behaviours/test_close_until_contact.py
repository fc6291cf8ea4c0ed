"""`close_until_contact`: both fingers close; each stops at its own contact; clear failures."""

from __future__ import annotations

from py_trees.common import Status

from behaviours.capture_background import CaptureBackground
from behaviours.close_until_contact import CloseUntilContact
from behaviours.detect_object import DetectObject
from behaviours.wait_for_object import WaitForObject
from drivers.mock_scene import MockObject
from tests.behaviours.conftest import make_bench
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.synthetic import ObjectState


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


def _vision_contact_closure() -> dict[str, float]:
    """Where each finger first overlaps the (centred, soft) mock object: vision alone."""
    vision = make_bench([*_prepare(), CloseUntilContact(name="close", stall_frames=0)])
    assert vision.run(300) == Status.SUCCESS
    return dict(vision.get(K.CONTACT_CLOSURE))


def _spring_force(bench, touch: dict[str, float], n_per_closure: float = 40.0, blind: str | None = None):
    """Pad force per finger: a spring from `touch` on; the `blind` finger reads 0 (off its pad)."""
    hand = bench.rig.hand

    def read() -> dict[str, float]:
        return {f: 0.0 if f == blind else max(0.0, n_per_closure * (hand.closure[f] - touch[f]))
                for f in hand.fingers}
    bench.rig.force.read = read


def test_force_confirms_a_finger_that_never_stalls():
    v = _vision_contact_closure()
    touch = {f: c + 0.02 for f, c in v.items()}  # the pads touch a little after the first overlap
    # the soft object gives way: with the stall rule alone the fingers close on well past it
    close = CloseUntilContact(name="close", stall_frames=3, contact_force_n=0.2, force_frames=2)
    bench = make_bench([*_prepare(), close])
    _spring_force(bench, touch)
    assert bench.run(300) == Status.SUCCESS
    got = bench.get(K.CONTACT_CLOSURE)
    events = bench.events("contact")
    assert {e.values["confirmed_by"] for e in events} == {"force"}
    for f in touch:
        # 0.2 N at 40 N per closure is 0.005 past the touch, plus two frames of closing
        assert touch[f] < got[f] < touch[f] + 0.03, (touch, got)
        assert next(e for e in events if e.values["finger"] == f).values["force_n"] >= 0.2


def test_a_single_frame_force_bump_is_not_a_contact():
    v = _vision_contact_closure()
    close = CloseUntilContact(name="close", stall_frames=30, contact_force_n=0.2, force_frames=2,
                              speed=0.3, timeout_s=1.0)
    bench = make_bench([*_prepare(), close])
    seen: dict[str, int] = {}
    hand = bench.rig.hand

    def bump() -> dict[str, float]:  # 1 N once, the first time a finger passes the overlap
        out = {}
        for f in hand.fingers:
            past = hand.closure[f] >= v[f]
            seen[f] = seen.get(f, 0) + past
            out[f] = 1.0 if seen[f] == 1 else 0.0
        return out
    bench.rig.force.read = bump
    assert bench.run(300) == Status.FAILURE
    assert bench.events("contact") == []


def test_the_partner_force_confirms_a_finger_touching_off_its_pad():
    v = _vision_contact_closure()
    touch = {f: c + 0.02 for f, c in v.items()}
    close = CloseUntilContact(name="close", stall_frames=30, contact_force_n=0.2, force_frames=2)
    bench = make_bench([*_prepare(), close])
    _spring_force(bench, touch, blind="left")
    hand = bench.rig.hand

    # the left finger pushes the item into the stopped right one: the right pad feels it
    def read() -> dict[str, float]:
        push = max(0.0, hand.closure["left"] - touch["left"])
        return {"left": 0.0, "right": 40.0 * (max(0.0, hand.closure["right"] - touch["right"]) + push)}
    bench.rig.force.read = read
    assert bench.run(300) == Status.SUCCESS
    by = {e.values["finger"]: e.values["confirmed_by"] for e in bench.events("contact")}
    assert by == {"right": "force", "left": "partner force"}
    assert bench.get(K.CONTACT_CLOSURE)["left"] < touch["left"] + 0.04


# a camera looking straight down the hand's -z (the synthetic scene's eye-in-hand view)
DOWN_MOUNT = {"camera_in_hand": {"position_mm": [0.0, 0.0, 130.0], "look_at_mm": [0.0, 0.0, 0.0]}}


def test_an_item_turning_while_the_fingers_close_requests_a_regrasp():
    from tests.behaviours.conftest import make_scripted_bench

    close = CloseUntilContact(name="close", stall_frames=3, rotation_deg=5.0)  # pressing on until it stalls
    bench = make_scripted_bench([*_prepare(), close], MockObject(start=ObjectState(x_m=0.006)), config=DOWN_MOUNT)
    bench.world.turn_deg_per_frame = 0.8
    assert bench.run(600) == Status.FAILURE
    assert close.feedback_message.endswith("deg while the fingers closed on it (limit 5 deg)"), close.feedback_message
    (event,) = bench.events("rotation_detected")
    assert 5.0 < abs(event.values["angle_deg"]) < 5.0 + 3 * 0.8, event.values
    assert bench.get(K.REGRASP_REQUEST) == close.feedback_message
    assert bench.get(K.CONTACT_CLOSURE) is None, "no contact is reported for a turned item"


def test_a_still_item_is_not_seen_turning_while_the_fingers_close():
    from tests.behaviours.conftest import make_scripted_bench

    close = CloseUntilContact(name="close", stall_frames=0, rotation_deg=2.0)
    bench = make_scripted_bench([*_prepare(), close], MockObject(start=ObjectState(x_m=0.006)), config=DOWN_MOUNT)
    assert bench.run(300) == Status.SUCCESS
    assert not bench.events("rotation_detected")


def test_the_turn_watch_needs_the_camera_mount():
    close = CloseUntilContact(name="close", rotation_deg=5.0)
    bench = make_bench([*_prepare(), close])
    assert bench.run(300) == Status.FAILURE
    assert close.feedback_message == ("rotation_deg needs the cell config's camera_in_hand mount (the turn is "
                                      "measured in the hand frame)")


def _rigid_item_pushing_back(bench, v: dict[str, float]) -> float:
    """The right pad meets a rigid item just past its overlap and stalls; the left meets it at
    closure sum S and then pushes it, and with it the right finger (holding only its position),
    open. Returns S."""
    hand = bench.rig.hand
    stop = {"right": v["right"] + 0.01}
    s = stop["right"] + v["left"] + 0.03
    step = hand.step

    def pushing_step(dt_s: float) -> None:
        hand.block_at["right"] = stop["right"]  # the rigid item, not the synthetic scene's soft one
        step(dt_s)
        over = hand.closure["left"] + hand.closure["right"] - s
        if over > 0:
            stop["right"] = hand.closure["right"] = max(0.0, hand.closure["right"] - over)
    hand.step = pushing_step
    return s


def test_a_stopped_finger_pushed_back_open_confirms_the_other():
    v = _vision_contact_closure()
    close = CloseUntilContact(name="close", stall_frames=3)
    bench = make_bench([*_prepare(), close])
    s = _rigid_item_pushing_back(bench, v)
    assert bench.run(300) == Status.SUCCESS
    by = {e.values["finger"]: e.values["confirmed_by"] for e in bench.events("contact")}
    assert by == {"right": "stall", "left": "partner pushed back"}
    got = bench.get(K.CONTACT_CLOSURE)
    # confirmed within a few frames of the push: the right was opened by little more than the threshold
    assert got["left"] < s - got["right"] + 0.02, (got, s)
    assert bench.rig.hand.closure["right"] > got["right"] - 0.02


def test_without_the_pushback_rule_the_stopped_finger_is_pushed_open():
    v = _vision_contact_closure()
    close = CloseUntilContact(name="close", stall_frames=3, pushback_closure=0.0)
    bench = make_bench([*_prepare(), close])
    _rigid_item_pushing_back(bench, v)
    bench.run(300)
    (right,) = [e.values["closure"] for e in bench.events("contact") if e.values["finger"] == "right"]
    # the left never stalls while it pushes: the right finger is driven open far past its contact
    assert bench.rig.hand.closure["right"] < right - 0.05, (right, bench.rig.hand.closure)
