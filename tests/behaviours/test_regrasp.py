"""`regrasp`: nothing on the first run; on a retry it opens, re-centres and counts, bounded."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from behaviours.capture_background import CaptureBackground
from behaviours.close_until_contact import CloseUntilContact
from behaviours.detect_object import DetectObject
from behaviours.regrasp import Regrasp
from behaviours.squeeze import Squeeze
from behaviours.wait_for_object import WaitForObject
from drivers.mock_scene import MockObject
from tests.behaviours.conftest import make_scripted_bench
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.synthetic import ObjectSpec, ObjectState
from vfgrasp_bt.core.preshape import Preshape

# upright and elongated, so its principal axis stays well defined while it is squashed
UPRIGHT = ObjectSpec(half_width_m=0.012, half_height_m=0.024)
WATCH_TURN = {"ifg1": 0.05, "ifg2": 1e6, "ifg3": 1e6, "ifg4": 1e6}


def _loop(regrasp, attempts=3):
    attempt = py_trees.composites.Sequence("attempt", memory=True, children=[
        regrasp, CloseUntilContact(name="close", stall_frames=0),
        Squeeze(name="squeeze", speed=0.1, thresholds=WATCH_TURN, rotation_deg=4.0)])
    retry = py_trees.decorators.Retry("retry", attempt, num_failures=attempts)
    return [CaptureBackground(name="bg", frames=2, settle_frames=0), WaitForObject(name="wait"),
            DetectObject(name="detect"), retry]


def test_first_run_does_nothing():
    regrasp = Regrasp(name="regrasp")
    bench = make_scripted_bench(_loop(regrasp), MockObject(spec=UPRIGHT))
    assert bench.run(400) == Status.SUCCESS
    assert regrasp.runs == 1
    assert bench.get(K.REGRASP_COUNT) == 0
    assert not bench.events("regrasp")


def test_an_off_centre_object_that_turns_is_regrasped_centred_and_then_held():
    regrasp = Regrasp(name="regrasp", min_shift_mm=1.0)
    # 6 mm to the right of the hand centre; an off-centre squeeze makes it turn
    bench = make_scripted_bench(_loop(regrasp), MockObject(spec=UPRIGHT, start=ObjectState(x_m=0.006)))
    bench.world.turn_deg_per_frame = 0.8
    x0 = bench.rig.arm.pose().x_mm
    assert bench.run(1500) == Status.SUCCESS
    (event,) = bench.events("regrasp")
    assert event.values["count"] == 1 and event.snapshot
    assert "turned" in event.message
    shift = bench.rig.arm.pose().x_mm - x0
    assert 4.0 < shift < 8.0, f"the approach moved {shift:.1f} mm towards the object (6 mm off)"
    assert bench.get(K.REGRASP_COUNT) == 1
    assert bench.get(K.REGRASP_REQUEST) == ""
    assert bench.get(K.GRASP_DECISION).index == "ifg1", "the second grasp completed"
    opened = [c for _, c in bench.rig.hand.commands if max(c.values()) == 0.0]
    assert opened, "the hand was opened before the re-approach"


def test_bounded():
    regrasp = Regrasp(name="regrasp", max_regrasps=1, centre=False)
    bench = make_scripted_bench(_loop(regrasp, attempts=5), MockObject(spec=UPRIGHT, start=ObjectState(x_m=0.006)))
    bench.world.turn_deg_per_frame = 0.8   # never centred: keeps turning
    assert bench.run(3000) == Status.FAILURE
    assert regrasp.feedback_message.startswith("regrasp limit 1 reached (last: ")
    assert len(bench.events("regrasp")) == 1


def _dropped_loop(regrasp, rise_mm: float | None = None, exhausted: str = ""):
    import py_trees as pt

    class LoseItem(pt.behaviour.Behaviour):
        """Stands in for a lift that saw the item leave the hand: records the drop and fails once."""

        def __init__(self):
            super().__init__("lose")
            self.bb = self.attach_blackboard_client("lose")
            self.bb.register_key(K.ITEM_DROPPED, access=pt.common.Access.WRITE)
            self.bb.register_key(K.REGRASP_REQUEST, access=pt.common.Access.WRITE)
            self.bb.register_key(K.ITEM_RISE_MM, access=pt.common.Access.WRITE)
            self.bb.register_key(K.GRIP_EXHAUSTED, access=pt.common.Access.WRITE)
            self.failed = False

        def update(self):
            if self.failed:
                return Status.SUCCESS
            self.failed = True
            if exhausted:
                self.bb.set(K.GRIP_EXHAUSTED, exhausted)
                self.bb.set(K.REGRASP_REQUEST, exhausted)
                return Status.FAILURE
            self.bb.set(K.ITEM_DROPPED, "object left the fingers during the lift")
            self.bb.set(K.REGRASP_REQUEST, "object left the fingers during the lift")
            if rise_mm is not None:
                self.bb.set(K.ITEM_RISE_MM, rise_mm)
            return Status.FAILURE

    attempt = py_trees.composites.Sequence("attempt", memory=True, children=[regrasp, LoseItem()])
    return [CaptureBackground(name="bg", frames=2, settle_frames=0), WaitForObject(name="wait"),
            DetectObject(name="detect"), py_trees.decorators.Retry("retry", attempt, num_failures=3)]


def test_a_dropped_item_is_not_regrasped_by_default():
    regrasp = Regrasp(name="regrasp")
    bench = make_scripted_bench(_dropped_loop(regrasp), MockObject(spec=UPRIGHT))
    assert bench.run(800) == Status.FAILURE
    assert regrasp.feedback_message == ("the item was dropped (object left the fingers during the lift): a run "
                                        "with a drop is not a success (recover_drops is off)")
    assert not bench.events("regrasp")


def test_an_item_no_allowed_grip_carries_is_not_regrasped():
    regrasp = Regrasp(name="regrasp", recover_drops=True, centre=False)
    bench = make_scripted_bench(_dropped_loop(regrasp, exhausted="it slips at the ceiling"), MockObject(spec=UPRIGHT))
    assert bench.run(800) == Status.FAILURE
    assert regrasp.feedback_message == "not regrasped: it slips at the ceiling"
    assert not bench.events("regrasp")


def test_recover_drops_regrasps_and_records_the_recovery():
    regrasp = Regrasp(name="regrasp", recover_drops=True, centre=False)
    bench = make_scripted_bench(_dropped_loop(regrasp), MockObject(spec=UPRIGHT))
    assert bench.run(800) == Status.SUCCESS
    (event,) = bench.events("recovered_from_drop")
    assert event.message == ("recovered from a drop (recover_drops): regrasping after object left the "
                             "fingers during the lift")
    assert bench.get(K.ITEM_DROPPED) == ""


def test_an_item_the_lift_left_on_the_table_is_regrasped():
    regrasp = Regrasp(name="regrasp", left_behind_mm=3.0, centre=False)
    bench = make_scripted_bench(_dropped_loop(regrasp, rise_mm=0.8), MockObject(spec=UPRIGHT))
    assert bench.run(800) == Status.SUCCESS
    (event,) = bench.events("left_behind")
    assert event.message == ("the item never rose more than 0.8 mm: the fingers slid up over it and left it on "
                             "the table, regrasping after object left the fingers during the lift")
    assert not bench.events("recovered_from_drop") and bench.get(K.ITEM_DROPPED) == ""


@pytest.mark.parametrize("rise_mm", [12.0, None])
def test_an_item_that_rose_before_it_was_lost_is_a_drop(rise_mm):
    regrasp = Regrasp(name="regrasp", left_behind_mm=3.0, centre=False)
    bench = make_scripted_bench(_dropped_loop(regrasp, rise_mm=rise_mm), MockObject(spec=UPRIGHT))
    assert bench.run(800) == Status.FAILURE
    assert regrasp.feedback_message.endswith("(recover_drops is off)")
    assert not bench.events("left_behind")


# a camera looking straight down the hand's -z (image x along hand x, image down along hand -y),
# like the synthetic scene's eye-in-hand view
DOWN_MOUNT = {"camera_in_hand": {"position_mm": [0.0, 0.0, 130.0], "look_at_mm": [0.0, 0.0, 0.0]}}


def _regrasped_off_centre_both_axes(config, **params):
    """Runs the grasp loop on an object off centre in both axes until it is held after one regrasp;
    returns the bench, the arm's pose before and that regrasp's event."""
    regrasp = Regrasp(name="regrasp", min_shift_mm=1.0, **params)
    # 6 mm right of the fingers' midline (it turns when squeezed) and 8 mm low in the image
    obj = MockObject(spec=UPRIGHT, start=ObjectState(x_m=0.006, y_m=0.008))
    bench = make_scripted_bench(_loop(regrasp), obj, config=config)
    bench.world.turn_deg_per_frame = 0.8
    bench.world.track_arm_y = True
    start = bench.rig.arm.pose()
    assert bench.run(1500) == Status.SUCCESS
    (event,) = bench.events("regrasp")
    return bench, start, event


def test_with_the_camera_mount_the_regrasp_also_centres_across_the_fingers():
    bench, start, event = _regrasped_off_centre_both_axes(DOWN_MOUNT)
    assert event.values["across"] == "centred"
    dx, dy = bench.rig.arm.pose().x_mm - start.x_mm, bench.rig.arm.pose().y_mm - start.y_mm
    assert 4.0 < dx < 8.0, f"closing axis: moved {dx:.1f} mm (6 mm off)"
    # 8 mm down the image is 8 mm towards hand -y for this mount
    assert -10.0 < dy < -6.0, f"across: moved {dy:.1f} mm (8 mm off)"
    assert event.values["shift_y_mm"] == round(dy, 2)
    assert abs(event.values["offset_y_mm"]) < 2.0, "re-measured after the shift: centred across"
    assert bench.get(K.GRASP_DECISION).index == "ifg1", "the second grasp completed"


def test_without_a_camera_mount_only_the_closing_axis_is_corrected():
    bench, start, event = _regrasped_off_centre_both_axes(None)
    assert event.values["across"] == "no camera_in_hand mount or depth"
    assert event.values["shift_y_mm"] == 0.0 and event.values["offset_y_mm"] is None
    assert bench.rig.arm.pose().y_mm == start.y_mm
    assert 4.0 < bench.rig.arm.pose().x_mm - start.x_mm < 8.0


def test_across_can_be_turned_off():
    bench, start, event = _regrasped_off_centre_both_axes(DOWN_MOUNT, across=False)
    assert event.values["across"] == "off"
    assert bench.rig.arm.pose().y_mm == start.y_mm


def test_centre_first_centres_the_open_hand_before_the_first_close_without_counting_a_regrasp():
    regrasp = Regrasp(name="regrasp", min_shift_mm=1.0, centre_first=True)
    # off centre in both axes; it does not turn, so the first grasp holds
    obj = MockObject(spec=UPRIGHT, start=ObjectState(x_m=0.006, y_m=0.008))
    bench = make_scripted_bench(_loop(regrasp), obj, config=DOWN_MOUNT)
    bench.world.track_arm_y = True
    start = bench.rig.arm.pose()
    assert bench.run(1500) == Status.SUCCESS
    assert regrasp.runs == 1 and not bench.events("regrasp")
    assert bench.get(K.REGRASP_COUNT) == 0, "centring is not a regrasp"
    (event,) = bench.events("centred")
    dx, dy = bench.rig.arm.pose().x_mm - start.x_mm, bench.rig.arm.pose().y_mm - start.y_mm
    assert 4.0 < dx < 8.0 and -10.0 < dy < -6.0, f"moved {dx:.1f}, {dy:.1f} mm (6 and 8 mm off)"
    assert event.values["across"] == "centred" and abs(event.values["offset_y_mm"]) < 2.0
    first_close = next(i for i, (_, c) in enumerate(bench.rig.hand.commands) if max(c.values()) > 0.0)
    assert bench.rig.arm.moves and all(t <= bench.rig.hand.commands[first_close][0] for t, *_ in bench.rig.arm.moves), \
        "the arm moved before the fingers closed"


def test_without_centre_first_the_first_attempt_keeps_the_pose():
    regrasp = Regrasp(name="regrasp", min_shift_mm=1.0)
    bench = make_scripted_bench(_loop(regrasp), MockObject(spec=UPRIGHT, start=ObjectState(x_m=0.006)),
                                config=DOWN_MOUNT)
    start = bench.rig.arm.pose()
    assert bench.run(1500) == Status.SUCCESS
    assert not bench.events("centred") and bench.rig.arm.pose() == start


def test_after_a_low_approach_the_regrasp_opens_only_to_the_pre_shape():
    regrasp = Regrasp(name="regrasp", min_shift_mm=1.0)
    bench = make_scripted_bench(_loop(regrasp), MockObject(spec=UPRIGHT, start=ObjectState(x_m=0.006)))
    bench.world.turn_deg_per_frame = 0.8
    py_trees.blackboard.Blackboard.set(K.GRASP_PRESHAPE, Preshape(low=True, closure=0.05, dz_mm=-4.0))
    assert bench.run(1500) == Status.SUCCESS
    assert len(bench.events("regrasp")) == 1
    commands = [c for _, c in bench.rig.hand.commands]
    opened = commands.index({"left": 0.05, "right": 0.05})   # the regrasp opening (the first close began at 0)
    assert min(min(c.values()) for c in commands[opened:]) == pytest.approx(0.05), "never wider than the pre-shape"
