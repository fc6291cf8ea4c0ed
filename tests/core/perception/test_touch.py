"""touch: a finger's visual contact confirmed by stall, force, the partner's force or push-back."""

from __future__ import annotations

import pytest

from vfgrasp_bt.core.perception.contact import Contact, FingerContact
from vfgrasp_bt.core.perception.touch import TouchSettings, TouchWatch

OPEN = {"left": 0.0, "right": 0.0}


def _settings(**kw) -> TouchSettings:
    values = {"overlap_px": 10.0, "stall_frames": 0, "stall_closure": 0.004, "contact_force_n": 0.0,
              "pushback_closure": 0.0, "force_frames": 2}
    return TouchSettings(**{**values, **kw})


def _contact(left_px: int, right_px: int) -> Contact:
    return Contact({"left": FingerContact(left_px, left_px > 10), "right": FingerContact(right_px, right_px > 10)},
                   3, 10.0)


def test_the_overlap_alone_is_contact_without_a_confirmation_and_each_finger_touches_once():
    watch = TouchWatch(_settings(), OPEN)
    present = {"left": 0.2, "right": 0.3}
    assert watch.confirm(None, present, None) == [], "no contact reading: nothing to confirm"
    (touch,) = watch.confirm(_contact(10, 11), present, None)
    assert (touch.finger, touch.closure, touch.overlap_px, touch.confirmed_by, touch.force_n) == \
        ("right", 0.3, 11, "stall", None), "10 px is not more than the 10 px threshold"
    assert watch.touched == {"right": 0.3}
    assert watch.confirm(_contact(0, 50), {"left": 0.2, "right": 0.4}, None) == [], "touched already"


def test_a_finger_starting_to_move_is_not_stalled():
    # closing from rest, the first frames move little: that is acceleration, not an object
    watch = TouchWatch(_settings(stall_frames=2, stall_closure=0.006), {"left": 0.007})
    watch.history = {"left": [0.007, 0.007, 0.011]}
    assert not watch._stalled("left")
    watch.history = {"left": [0.200, 0.202, 0.203]}  # slowed to a fifth of its free speed
    assert watch._stalled("left")
    watch.history = {"left": [0.190, 0.200, 0.210]}  # free closing: 0.01 per frame
    assert not watch._stalled("left")


def test_a_stall_is_judged_over_the_last_frames():
    watch = TouchWatch(_settings(stall_frames=2), OPEN)
    for c in (0.1, 0.2, 0.201, 0.202):
        watch.new_frame({"left": c, "right": 0.0}, None)
    assert watch.history["left"] == [0.2, 0.201, 0.202]
    assert [t.confirmed_by for t in watch.confirm(_contact(30, 0), {"left": 0.202, "right": 0.0}, None)] == ["stall"]


def test_force_confirms_after_force_frames_in_a_row():
    watch = TouchWatch(_settings(stall_frames=5, contact_force_n=1.0, force_frames=2), OPEN)
    present = {"left": 0.2, "right": 0.2}
    watch.new_frame(present, {"left": 1.2, "right": 0.0})
    assert watch.confirm(_contact(30, 30), present, {"left": 1.2, "right": 0.0}) == []
    watch.new_frame(present, {"left": 1.3, "right": 0.0})
    (touch,) = watch.confirm(_contact(30, 30), present, {"left": 1.3, "right": 0.0})
    assert (touch.finger, touch.confirmed_by, touch.force_n) == ("left", "force", 1.3)
    watch.new_frame(present, {"left": 1.3, "right": 0.0})
    watch.new_frame(present, {"left": 0.5, "right": 0.0})
    assert watch.pressed_frames["left"] == 0, "a bump that goes away starts the count again"


def test_the_item_pressed_into_a_stopped_finger_confirms_the_other():
    watch = TouchWatch(_settings(stall_frames=5, contact_force_n=1.0, force_frames=1), OPEN)
    present = {"left": 0.2, "right": 0.25}
    watch.new_frame(present, {"left": 0.0, "right": 1.0})
    assert [t.finger for t in watch.confirm(_contact(0, 30), present, {"left": 0.0, "right": 1.0})] == ["right"]
    watch.new_frame(present, {"left": 0.0, "right": 2.1})   # +1.1 N on the stopped right finger
    (touch,) = watch.confirm(_contact(30, 30), present, {"left": 0.0, "right": 2.1})
    assert (touch.finger, touch.confirmed_by, touch.force_n) == ("left", "partner force", 0.0)
    assert watch.all_touched


def test_a_stopped_finger_pushed_open_confirms_the_other():
    watch = TouchWatch(_settings(stall_frames=5, pushback_closure=0.01), OPEN)
    watch.touched["right"] = 0.3
    assert watch.confirm(_contact(30, 0), {"left": 0.2, "right": 0.295}, None) == [], "0.005 is a soft spring-back"
    (touch,) = watch.confirm(_contact(30, 0), {"left": 0.2, "right": 0.285}, None)
    assert touch.confirmed_by == "partner pushed back"


def test_the_closing_command_holds_touched_fingers_and_ramps_the_others_to_the_limit():
    watch = TouchWatch(_settings(), {"left": 0.1, "right": 0.2})
    watch.touched["right"] = 0.31
    assert watch.closing_command(2.0, 0.25, 0.95) == {"left": 0.6, "right": 0.31}
    assert watch.closing_command(10.0, 0.25, 0.95)["left"] == 0.95


def test_with_a_lead_cap_a_held_back_finger_is_commanded_only_a_little_ahead():
    watch = TouchWatch(_settings(), {"left": 0.1, "right": 0.1})
    # after 1 s at 0.25/s the ramp is at 0.35; the left finger is held back at 0.12
    cmd = watch.closing_command(1.0, 0.25, 0.95, present={"left": 0.12, "right": 0.34}, max_lead=0.02)
    assert cmd == pytest.approx({"left": 0.14, "right": 0.35})
    assert watch.closing_command(1.0, 0.25, 0.95, present={"left": 0.12, "right": 0.34})["left"] == 0.35
