"""`lift`: follows the path; guards detect slips; tightening reacts, bounded; loss fails."""

from __future__ import annotations

import dataclasses

from py_trees.common import Status

from behaviours._guard import GUARD_PARAMS, watch_settings
from behaviours.capture_background import CaptureBackground
from behaviours.close_until_contact import CloseUntilContact
from behaviours.detect_object import DetectObject
from behaviours.lift import Lift
from behaviours.place import Place
from behaviours.squeeze import Squeeze
from behaviours.wait_for_object import WaitForObject
from tests.behaviours.conftest import make_scripted_bench
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.grip_watch import GripWatchSettings
from vfgrasp_bt.core.types import Pose

STOP_WHEN_BLOCKED = {"ifg1": 0.05, "ifg2": 1e6, "ifg3": 1e6, "ifg4": 1e6}


def _carry(lift):
    return [CaptureBackground(name="bg", frames=2, settle_frames=0), WaitForObject(name="wait"),
            DetectObject(name="detect"), CloseUntilContact(name="close", stall_frames=0),
            Squeeze(name="squeeze", speed=0.1, thresholds=STOP_WHEN_BLOCKED), lift]


def test_a_clean_lift_follows_the_path():
    lift = Lift(name="lift", lift_mm=30, disturbance="shake", amplitude_mm=10, cycles=1)
    bench = make_scripted_bench(_carry(lift))
    z0 = bench.rig.arm.pose().z_mm
    assert bench.run(800) == Status.SUCCESS
    assert abs(bench.rig.arm.pose().z_mm - (z0 + 30)) < 1e-6
    ys = [p.y_mm for _, p, _ in bench.rig.arm.moves]
    assert max(ys) == 10 and min(ys) == -10, "the shake went both ways"
    assert bench.get(K.GUARD_EVENTS) == ()
    assert bench.events("lifted")


def test_a_slow_lift_off_goes_first_then_the_path():
    lift = Lift(name="lift", lift_mm=30, lift_off_mm=10, lift_off_speed_mm_s=5, disturbance="shake",
                amplitude_mm=10, cycles=1)
    bench = make_scripted_bench(_carry(lift))
    z0 = bench.rig.arm.pose().z_mm
    assert bench.run(4000) == Status.SUCCESS
    moves = bench.rig.arm.moves
    first = moves[-len(lift.waypoints)]
    assert abs(first[1].z_mm - (z0 + 10)) < 1e-6 and first[2] == 5, first
    assert [w.speed_mm_s for w in lift.waypoints][:2] == [5, 100]
    assert abs(bench.rig.arm.pose().z_mm - (z0 + 30)) < 1e-6


def test_a_slip_in_the_slow_start_re_seats_the_item_then_starts_again():
    lift = Lift(name="lift", lift_mm=30, lift_off_mm=10, lift_off_speed_mm_s=5, speed_mm_s=40, drop_px=3,
                tighten_step=0.03, max_tightens=3)
    bench = make_scripted_bench(_carry(lift))
    z0 = bench.rig.arm.pose().z_mm
    bench.world.slip_px_per_frame = 1.5
    bench.world.slip_stops_at_closure = 0.05   # two tightening steps stop the slip
    assert bench.run(4000) == Status.SUCCESS
    reseats = bench.events("reseat")
    assert len(reseats) == len(bench.events("tighten")) == 2
    moves = [(round(p.z_mm - z0, 6), v) for _, p, v in bench.rig.arm.moves][-7:]
    # slow start, back down, slow start, back down, slow start, then the lift at its own speed
    assert moves[:6] == [(10, 5), (0, 5), (10, 5), (0, 5), (10, 5), (30, 40)], moves
    assert bench.events("lifted")[0].values["reseats"] == 2
    assert abs(bench.rig.arm.pose().z_mm - (z0 + 30)) < 1e-6


def test_a_slip_in_the_slow_start_with_the_hold_at_its_ceiling_ends_the_lift():
    import py_trees as pt

    class AtCeiling(pt.behaviour.Behaviour):
        """Stands in for a force servo whose target can rise no more."""

        def __init__(self):
            super().__init__("servo")
            self.bb = self.attach_blackboard_client("servo")
            self.bb.register_key(K.HOLD_AT_CEILING, access=pt.common.Access.WRITE)

        def update(self):
            self.bb.set(K.HOLD_AT_CEILING, True)
            return Status.SUCCESS

    lift = Lift(name="lift", lift_mm=30, lift_off_mm=10, lift_off_speed_mm_s=5, speed_mm_s=40, drop_px=3,
                max_tightens=3)
    bench = make_scripted_bench([AtCeiling(), *_carry(lift)])
    bench.world.slip_px_per_frame = 1.5
    assert bench.run(4000) == Status.FAILURE
    assert lift.feedback_message.startswith("the item slips in the slow start with the force servo's hold at its "
                                            "ceiling")
    assert bench.get(K.REGRASP_REQUEST) == lift.feedback_message
    assert not bench.events("reseat") and bench.rig.arm.stopped


def test_without_reseat_a_slip_in_the_slow_start_only_tightens():
    lift = Lift(name="lift", lift_mm=30, lift_off_mm=10, lift_off_speed_mm_s=5, speed_mm_s=40, drop_px=3,
                tighten_step=0.03, max_tightens=3, reseat=False)
    bench = make_scripted_bench(_carry(lift))
    z0 = bench.rig.arm.pose().z_mm
    bench.world.slip_px_per_frame = 1.5
    bench.world.slip_stops_at_closure = 0.05
    assert bench.run(4000) == Status.SUCCESS
    assert not bench.events("reseat") and len(bench.events("tighten")) == 2
    assert [round(p.z_mm - z0, 6) for _, p, _ in bench.rig.arm.moves][-2:] == [10, 30]


def test_a_slip_is_caught_by_tightening():
    lift = Lift(name="lift", lift_mm=40, speed_mm_s=40, drop_px=3, tighten_step=0.03, max_tightens=3)
    bench = make_scripted_bench(_carry(lift))
    bench.world.slip_px_per_frame = 1.5
    bench.world.slip_stops_at_closure = 0.05   # two tightening steps stop the slip
    assert bench.run(800) == Status.SUCCESS
    tightens = bench.events("tighten")
    assert len(tightens) == 2
    guards = bench.get(K.GUARD_EVENTS)
    assert [g.kind for g in guards] == ["drop", "drop"]
    assert all(g.value > 3 and g.stage == "lift" for g in guards)
    assert all(e.snapshot for e in bench.events("drop_detected"))


def test_a_slip_that_tightening_cannot_stop_fails():
    lift = Lift(name="lift", lift_mm=40, speed_mm_s=40, drop_px=3, max_tightens=2)
    bench = make_scripted_bench(_carry(lift))
    bench.world.slip_px_per_frame = 1.5
    assert bench.run(800) == Status.FAILURE
    assert lift.feedback_message == "drop detected again after 2 tightening(s): the grip cannot hold the object"
    assert bench.get(K.REGRASP_REQUEST) == lift.feedback_message
    assert bench.rig.arm.stopped, "the arm is stopped when the lift fails"


def test_policy_fail_stops_at_the_first_detection():
    lift = Lift(name="lift", lift_mm=40, speed_mm_s=40, drop_px=3, on_detection="fail")
    bench = make_scripted_bench(_carry(lift))
    bench.world.slip_px_per_frame = 1.5
    assert bench.run(800) == Status.FAILURE
    assert lift.feedback_message.startswith("drop detected during the lift (+")
    assert not bench.events("tighten")


def test_an_object_lost_from_view_fails():
    lift = Lift(name="lift", lift_mm=40, speed_mm_s=40)
    bench = make_scripted_bench(_carry(lift))
    bench.world.vanish_at_z_mm = bench.rig.arm.pose().z_mm + 10
    assert bench.run(800) == Status.FAILURE
    assert lift.feedback_message == "object lost from view for 3 frames during the lift"


# a camera looking straight down the hand's -z (the synthetic scene's eye-in-hand view)
DOWN_MOUNT = {"camera_in_hand": {"position_mm": [0.0, 0.0, 130.0], "look_at_mm": [0.0, 0.0, 0.0]}}


def test_with_the_camera_mount_the_lift_follows_the_items_rise():
    lift = Lift(name="lift", lift_mm=30, disturbance="none")
    bench = make_scripted_bench(_carry(lift), config=DOWN_MOUNT)
    assert bench.run(800) == Status.SUCCESS
    # the held item rises with the hand: its depth in the eye-in-hand view stays, the arm goes up 30 mm
    assert abs(bench.get(K.ITEM_RISE_MM) - 30.0) < 2.0, bench.get(K.ITEM_RISE_MM)


def test_without_a_camera_mount_the_rise_is_not_measured():
    lift = Lift(name="lift", lift_mm=30, disturbance="none")
    bench = make_scripted_bench(_carry(lift))
    assert bench.run(800) == Status.SUCCESS
    assert bench.get(K.ITEM_RISE_MM) is None


def _pushed_up_into_the_hand(inward: str):
    lift = Lift(name="lift", lift_mm=40, speed_mm_s=40, drop_px=3, max_tightens=3, inward=inward)
    bench = make_scripted_bench(_carry(lift))
    bench.world.slip_px_per_frame = -1.5   # up the image, towards the fingers' centroid
    bench.world.slip_stops_at_closure = 0.05
    return lift, bench


def test_an_item_pushed_up_into_the_hand_is_only_noted_with_inward_note():
    _lift, bench = _pushed_up_into_the_hand("note")
    bench.run(800)
    guards = bench.get(K.GUARD_EVENTS)
    assert guards and all(g.kind == "drop" and g.value < -3 for g in guards)
    assert not bench.events("tighten"), "tightening squeezes a wedged item out faster"


def test_by_default_an_item_pushed_up_into_the_hand_is_tightened_on_like_any_slip():
    _lift, bench = _pushed_up_into_the_hand("react")
    assert bench.run(800) == Status.SUCCESS
    assert len(bench.events("tighten")) == 2


def test_the_guard_parameters_are_the_grip_watch_settings():
    assert [q.name for q in GUARD_PARAMS] == [f.name for f in dataclasses.fields(GripWatchSettings)]
    lift = watch_settings(Lift(name="lift", drop_px=4.0, rotation_deg=12.0).p)
    assert (lift.drop_px, lift.rotation_deg, lift.on_detection) == (4.0, 12.0, "tighten")
    place = Place(name="place", to=Pose(250, 60, 30, 0))
    assert watch_settings(place.p, rotation_deg=0.0).rotation_deg == 0.0, "the place has no rotation guard"
