"""`verify_place`: the hand rises and looks; an item standing where it was put passes, others fail
with the reason."""

from __future__ import annotations

from dataclasses import replace

import py_trees
import pytest
from py_trees.common import Status

from behaviours.capture_background import CaptureBackground
from behaviours.detect_object import DetectObject
from behaviours.verify_place import VerifyPlace
from behaviours.wait import Wait
from behaviours.wait_for_object import WaitForObject
from drivers.mock_scene import SyntheticWorld
from tests.behaviours.conftest import make_bench
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.place_check import ItemSpot

# a camera looking straight down the hand's -z from 130 mm (the synthetic scene's eye-in-hand view)
DOWN_MOUNT = {"camera_in_hand": {"position_mm": [0.0, 0.0, 130.0], "look_at_mm": [0.0, 0.0, 0.0]}}


class PlacedWorld(SyntheticWorld):
    """The item after the release, on a table below a downward camera: `stays` (it keeps its world
    place: farther from the rising camera), `rides` (it rises with the hand: held by a finger),
    `rolls` (it moves across the image every frame) or `gone` (it leaves the view as the hand rises)."""

    def __init__(self, rig, how: str):
        super().__init__(rig)
        self.how = how
        self.z0_mm: float | None = None

    def _update(self) -> None:
        s = self.state
        if s is None:
            return
        arm_z = self.rig.arm.pose().z_mm
        if self.z0_mm is None:
            self.z0_mm = arm_z
        rise_m = (arm_z - self.z0_mm) / 1000.0
        base = self.obj.start
        if self.how == "stays":
            self.state = replace(base, z_m=base.z_m + rise_m)
        elif self.how == "rolls":
            self.state = replace(s, z_m=base.z_m + rise_m, x_m=s.x_m + (0.002 if rise_m > 0.005 else 0.0))
        elif self.how == "gone" and rise_m > 0.01:
            self.state = None


def _bench(how: str, verify: VerifyPlace, config: dict | None = DOWN_MOUNT):
    stages = [CaptureBackground(name="bg", frames=2, settle_frames=0), WaitForObject(name="wait"),
              DetectObject(name="detect"), Wait(name="released", duration_s=0.1), verify]
    bench = make_bench(stages, config=config)
    world = PlacedWorld(bench.rig, how)
    world.attach()
    bench.world = world
    return bench


def test_an_item_that_stays_where_it_was_set_down_passes():
    verify = VerifyPlace(name="verify", rise_mm=20.0, speed_mm_s=100.0)
    bench = _bench("stays", verify)
    start_z = bench.rig.arm.pose().z_mm
    assert bench.run(400) == Status.SUCCESS, verify.feedback_message
    assert bench.rig.arm.pose().z_mm == start_z + 20.0
    (event,) = bench.events("place_verified")
    assert event.values["offset_mm"] < 3.0 and event.values["moved_mm"] < 1.5
    assert abs(event.values["rose_mm"]) < 2.0


def test_an_item_that_rises_with_the_hand_fails():
    verify = VerifyPlace(name="verify", rise_mm=20.0, speed_mm_s=100.0)
    bench = _bench("rides", verify)
    assert bench.run(400) == Status.FAILURE
    assert verify.feedback_message.startswith("not placed: the item rose 2")
    assert verify.feedback_message.endswith("mm with the hand (it rose 20 mm): still held by a finger")


def test_a_rolling_item_fails():
    verify = VerifyPlace(name="verify", rise_mm=20.0, speed_mm_s=100.0)
    bench = _bench("rolls", verify)
    assert bench.run(400) == Status.FAILURE
    assert "it is rolling, sliding or falling" in verify.feedback_message


def test_an_item_no_longer_seen_fails():
    verify = VerifyPlace(name="verify", rise_mm=20.0, speed_mm_s=100.0)
    bench = _bench("gone", verify)
    assert bench.run(400) == Status.FAILURE
    assert verify.feedback_message == "not placed: the item is not seen below the hand after the release"


def test_an_item_away_from_where_it_was_carried_fails():
    verify = VerifyPlace(name="verify", rise_mm=20.0, speed_mm_s=100.0, tolerance_mm=5.0)
    bench = _bench("stays", verify)
    # `place` noted the item 12 mm along the fingers from the pads' centre
    py_trees.blackboard.Blackboard.set(K.PLACE_HELD_AT, ItemSpot(0.0, 12.0, 0.0, -10.0, 100))
    assert bench.run(400) == Status.FAILURE
    assert verify.feedback_message.startswith("not placed: the item stands 1")
    assert verify.feedback_message.endswith("mm from where it was carried (at most 5 mm)")


def _where_it_stands() -> dict:
    """What the check measures of the item that stays where it was set down (its world spot), on a
    bench of its own; the blackboard is cleared for the bench the test then runs."""
    seen = _bench("stays", VerifyPlace(name="verify", rise_mm=20.0, speed_mm_s=100.0))
    assert seen.run(400) == Status.SUCCESS
    (event,) = seen.events("place_verified")
    py_trees.blackboard.Blackboard.clear()
    return event.values


@pytest.mark.parametrize(("above_mm", "placed"), [(20.0, False), (3.0, True)])
def test_an_item_standing_lower_than_where_it_was_let_go_fell(above_mm, placed):
    seen = _where_it_stands()
    top = seen["top_mm"]
    verify = VerifyPlace(name="verify", rise_mm=20.0, speed_mm_s=100.0)
    bench = _bench("stays", verify)
    # `place` noted the item's top `above_mm` higher as the descent ended
    py_trees.blackboard.Blackboard.set(K.PLACE_LET_GO_AT, ItemSpot(seen["x_mm"], seen["y_mm"],
                                                                   top + above_mm, top - 20.0, 100))
    if placed:
        assert bench.run(400) == Status.SUCCESS, verify.feedback_message
        (event,) = bench.events("place_verified")
        assert event.values["fell_mm"] == pytest.approx(above_mm, abs=0.5)
    else:
        assert bench.run(400) == Status.FAILURE
        assert verify.feedback_message.startswith("not placed: the item fell 2")
        assert verify.feedback_message.endswith("mm when it was let go (at most 8 mm): released above the table")


@pytest.mark.parametrize(("lying_below_mm", "placed"), [(4.0, True), (25.0, False)])
def test_an_item_standing_higher_than_it_lay_when_picked_stands_on_its_side(lying_below_mm, placed):
    top = _where_it_stands()["top_mm"]
    verify = VerifyPlace(name="verify", rise_mm=20.0, speed_mm_s=100.0)
    bench = _bench("stays", verify)
    py_trees.blackboard.Blackboard.set(K.PLACE_LYING_TOP, top - lying_below_mm)   # `place` noted it from its size
    if placed:
        assert bench.run(400) == Status.SUCCESS, verify.feedback_message
        assert bench.events("place_verified")[0].values["above_lying_mm"] == pytest.approx(lying_below_mm, abs=0.5)
    else:
        assert bench.run(400) == Status.FAILURE
        assert verify.feedback_message.startswith("not placed: the item's top stands 2")
        assert verify.feedback_message.endswith("(at most 10 mm): it stands on its side")


def test_without_a_camera_mount_the_place_cannot_be_checked():
    verify = VerifyPlace(name="verify")
    bench = _bench("stays", verify, config=None)
    assert bench.run(400) == Status.FAILURE
    assert verify.feedback_message == "this cell has no camera_in_hand mount: the place cannot be checked in depth"
