"""`squeeze`: closes on after contact, stops at the first satisfied index, fails at its limits."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from behaviours.capture_background import CaptureBackground
from behaviours.close_until_contact import CloseUntilContact
from behaviours.detect_object import DetectObject
from behaviours.squeeze import Squeeze
from behaviours.wait_for_object import WaitForObject
from drivers.mock_scene import MockObject
from tests.behaviours.conftest import make_bench, make_scripted_bench
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.synthetic import ObjectState

OUT_OF_REACH = {"ifg1": 0.0, "ifg2": 1e6, "ifg3": 1e6, "ifg4": 1e6}


def _grasp(squeeze):
    return [CaptureBackground(name="bg", frames=2, settle_frames=0), WaitForObject(name="wait"),
            DetectObject(name="detect"), CloseUntilContact(name="close", stall_frames=0), squeeze]


def test_deformation_index_ends_the_squeeze_of_a_squashing_object():
    squeeze = Squeeze(name="squeeze", speed=0.1, thresholds={**OUT_OF_REACH, "ifg3": 0.1})
    bench = make_bench(_grasp(squeeze))
    assert bench.run(400) == Status.SUCCESS
    decision = bench.get(K.GRASP_DECISION)
    assert decision.index == "ifg3" and decision.value > 0.1 and decision.threshold == 0.1
    (event,) = bench.events("grasp_complete")
    assert event.snapshot and event.values["index"] == "ifg3"
    assert event.values["thresholds"] == {**OUT_OF_REACH, "ifg3": 0.1}
    held = dict(bench.rig.hand.target)
    bench.tick(5)
    assert bench.rig.hand.target == held, "after the decision the closure is held, not increased"
    assert bench.get(K.IFG) is None, "the indices are cleared when the squeeze ends"


def test_without_a_reachable_index_it_fails_at_the_travel_limit_and_crushes():
    squeeze = Squeeze(name="squeeze", speed=0.2, thresholds=OUT_OF_REACH, max_travel=0.3)
    bench = make_bench(_grasp(squeeze), MockObject(max_squash=0.6, damage_squash=0.3))
    assert bench.run(600) == Status.FAILURE
    assert squeeze.feedback_message.startswith("closure limit reached (left ")
    assert squeeze.feedback_message.endswith("before any grasp index was satisfied")
    assert bench.world.ground_truth()["damaged"] is True


def test_a_turning_object_requests_a_regrasp():
    squeeze = Squeeze(name="squeeze", speed=0.05, thresholds=OUT_OF_REACH, rotation_deg=5.0)
    bench = make_scripted_bench(_grasp(squeeze), MockObject(start=ObjectState(x_m=0.006)))
    bench.world.turn_deg_per_frame = 0.8
    assert bench.run(600) == Status.FAILURE
    assert squeeze.feedback_message.startswith("object turned +")
    assert squeeze.feedback_message.endswith("deg during the squeeze (limit 5 deg)")
    assert bench.get(K.REGRASP_REQUEST) == squeeze.feedback_message
    assert bench.events("rotation_detected")[0].snapshot


def test_times_out():
    squeeze = Squeeze(name="squeeze", speed=0.001, thresholds=OUT_OF_REACH, timeout_s=0.5)
    bench = make_bench(_grasp(squeeze))
    assert bench.run(400) == Status.FAILURE
    assert squeeze.feedback_message == "no grasp index satisfied within 0.5 s"


def test_settle_frames_start_the_indices_later():
    squeeze = Squeeze(name="squeeze", speed=0.1, thresholds={**OUT_OF_REACH, "ifg3": 0.1}, settle_frames=5)
    bench = make_bench(_grasp(squeeze))
    assert bench.run(400) == Status.SUCCESS
    decision = bench.get(K.GRASP_DECISION)
    assert decision.index == "ifg3"
    plain = Squeeze(name="squeeze", speed=0.1, thresholds={**OUT_OF_REACH, "ifg3": 0.1})
    other = make_bench(_grasp(plain))
    assert other.run(400) == Status.SUCCESS
    later, first = decision.closure, other.get(K.GRASP_DECISION).closure
    assert all(later[f] > first[f] for f in first), "the fingers kept closing while the item settled"


# a camera looking straight down the hand's -z (the synthetic scene's eye-in-hand view)
DOWN_MOUNT = {"camera_in_hand": {"position_mm": [0.0, 0.0, 130.0], "look_at_mm": [0.0, 0.0, 0.0]}}


def test_a_turn_read_from_the_tracked_texture_requests_a_regrasp():
    squeeze = Squeeze(name="squeeze", speed=0.05, thresholds=OUT_OF_REACH, rotation_deg=5.0,
                      rotation_from="tracked")
    bench = make_scripted_bench(_grasp(squeeze), MockObject(start=ObjectState(x_m=0.006)), config=DOWN_MOUNT)
    bench.world.turn_deg_per_frame = 0.8
    assert bench.run(600) == Status.FAILURE
    assert squeeze.feedback_message.endswith("deg during the squeeze (limit 5 deg)"), squeeze.feedback_message
    (event,) = bench.events("rotation_detected")
    assert event.values["rotation_from"] == "tracked"
    assert 5.0 < abs(event.values["angle_deg"]) < 5.0 + 3 * 0.8, event.values
    assert abs(event.values["angle_deg"]) == pytest.approx(bench.world.turned_deg, abs=1.5)
    assert bench.get(K.REGRASP_REQUEST) == squeeze.feedback_message


def test_a_standing_object_is_not_seen_turning_from_its_texture():
    squeeze = Squeeze(name="squeeze", speed=0.1, thresholds={**OUT_OF_REACH, "ifg3": 0.1}, rotation_deg=2.0,
                      rotation_from="tracked")
    bench = make_scripted_bench(_grasp(squeeze), MockObject(start=ObjectState(x_m=0.006)), config=DOWN_MOUNT)
    assert bench.run(400) == Status.SUCCESS
    assert not bench.events("rotation_detected")


def test_the_tracked_turn_needs_the_camera_mount():
    squeeze = Squeeze(name="squeeze", thresholds=OUT_OF_REACH, rotation_deg=5.0, rotation_from="tracked")
    bench = make_bench(_grasp(squeeze))
    assert bench.run(400) == Status.FAILURE
    assert squeeze.feedback_message == "rotation_from tracked needs the cell config's camera_in_hand mount"


@pytest.mark.parametrize("strain_from", ["image", "width"])
def test_max_strain_holds_a_squashing_object_before_it_is_crushed(strain_from):
    # no index can fire: without the strain watch this squeeze crushes the object (the test above)
    squeeze = Squeeze(name="squeeze", speed=0.2, thresholds=OUT_OF_REACH, max_travel=0.3, max_strain=0.1,
                      strain_from=strain_from)
    bench = make_bench(_grasp(squeeze), MockObject(max_squash=0.6, damage_squash=0.3))
    assert bench.run(600) == Status.SUCCESS, squeeze.feedback_message
    decision = bench.get(K.GRASP_DECISION)
    assert decision.index == "strain" and decision.threshold == 0.1 and 0.1 <= decision.value < 0.2
    bound = decision.strain_bound   # the lift and the place tighten no further than the limit
    assert bound.measure == strain_from and bound.max_strain == 0.1 and bound.width0_mm > 0
    (event,) = bench.events("grasp_complete")
    assert event.values["index"] == "strain" and event.values["strain"] == pytest.approx(decision.value, abs=1e-4)
    assert "reached max_strain 0.1" in event.message
    held = dict(bench.rig.hand.target)
    bench.tick(5)
    assert bench.rig.hand.target == held, "held where the limit was reached"
    assert bench.world.ground_truth()["damaged"] is False
