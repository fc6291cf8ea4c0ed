"""`place`: above the place pose, then down; clear failures."""

from __future__ import annotations

import itertools

import py_trees
import pytest
from py_trees.common import Status

from behaviours.place import Place
from tests.behaviours.conftest import make_bench
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.types import Pose

TO = {"x_mm": 250, "y_mm": 60, "z_mm": 30}


def test_approaches_from_above_then_lowers():
    place = Place(name="place", to=TO, above_mm=40, speed_mm_s=200, lower_speed_mm_s=50, watch=False)
    bench = make_bench([place])
    assert bench.run(300) == Status.SUCCESS
    moves = [(p, v) for _, p, v in bench.rig.arm.moves]
    assert moves == [(Pose(250, 60, 70, 0), 200.0), (Pose(250, 60, 30, 0), 50.0)]
    assert bench.rig.arm.pose() == Pose(250, 60, 30, 0)
    assert bench.events("placed")


def test_the_place_notes_how_high_the_item_stands_lying_as_it_was_picked():
    from vfgrasp_bt.core.perception.item_size import ItemSize

    place = Place(name="place", to=TO, above_mm=40, watch=False)
    bench = make_bench([place])
    # measured at the grasp pose before the pick: the table 30 mm under the hand, the item 12 mm high
    py_trees.blackboard.Blackboard.set(K.ITEM_SIZE, ItemSize(40.0, 40.0, 12.0, 15000.0, -30.0, 500))
    assert bench.run(300) == Status.SUCCESS
    assert py_trees.blackboard.Blackboard.get(K.PLACE_LYING_TOP) == pytest.approx(30.0 - 30.0 + 12.0)


def test_the_descents_last_mm_go_slowly():
    place = Place(name="place", to=TO, above_mm=40, speed_mm_s=200, lower_speed_mm_s=50, slow_last_mm=8,
                  slow_speed_mm_s=10, watch=False)
    bench = make_bench([place])
    assert bench.run(600) == Status.SUCCESS
    moves = [(p, v) for _, p, v in bench.rig.arm.moves]
    assert moves == [(Pose(250, 60, 70, 0), 200.0), (Pose(250, 60, 38, 0), 50.0), (Pose(250, 60, 30, 0), 10.0)]


def test_times_out():
    place = Place(name="place", to=TO, speed_mm_s=1.0, timeout_s=0.5, watch=False)
    bench = make_bench([place])
    assert bench.run(300) == Status.FAILURE
    assert place.feedback_message == "not placed within 0.5 s"
    assert bench.rig.arm.motion is None, "the running move is cancelled"


def _carry_then_place(place):
    from behaviours.capture_background import CaptureBackground
    from behaviours.close_until_contact import CloseUntilContact
    from behaviours.detect_object import DetectObject
    from behaviours.lift import Lift
    from behaviours.squeeze import Squeeze
    from behaviours.wait_for_object import WaitForObject

    stop = {"ifg1": 0.05, "ifg2": 1e6, "ifg3": 1e6, "ifg4": 1e6}
    return [CaptureBackground(name="bg", frames=2, settle_frames=0), WaitForObject(name="wait"),
            DetectObject(name="detect"), CloseUntilContact(name="close", stall_frames=0),
            Squeeze(name="squeeze", speed=0.1, thresholds=stop), Lift(name="lift", lift_mm=10, speed_mm_s=40),
            place]


def test_an_object_lost_during_the_place_fails_the_run():
    from tests.behaviours.conftest import make_bench, make_scripted_bench

    here = make_bench([]).rig.arm.pose()   # the place is straight below the lift: no image shift
    place = Place(name="place", to={"x_mm": here.x_mm, "y_mm": here.y_mm, "z_mm": here.z_mm},
                  above_mm=60, speed_mm_s=40)
    bench = make_scripted_bench(_carry_then_place(place))
    bench.world.vanish_at_z_mm = bench.rig.arm.pose().z_mm + 30   # above the lift, below the approach
    assert bench.run(1200) == Status.FAILURE
    assert place.feedback_message == "object lost from view for 3 frames during the place"
    assert not bench.events("placed")


def test_set_down_opens_the_fingers_slowly_at_the_place_pose():
    place = Place(name="place", to=TO, above_mm=0, watch=False, set_down_speed_per_s=0.5, set_down_closure=0.1)
    bench = make_bench([place])
    hand = bench.rig.hand
    hand.closure, hand.target = dict.fromkeys(hand.fingers, 0.4), dict.fromkeys(hand.fingers, 0.4)  # holding it
    assert bench.run(300) == Status.SUCCESS
    assert bench.rig.arm.pose() == Pose(250, 60, 30, 0)
    opening = [c["left"] for _, c in bench.rig.hand.commands]
    assert opening[0] == pytest.approx(0.4, abs=0.02) and opening[-1] == pytest.approx(0.1)
    assert all(b <= a + 1e-9 for a, b in itertools.pairwise(opening)), "never closes again"
    assert len(set(round(c, 3) for c in opening)) > 10, "a ramp (0.3 at 0.5/s over ~0.6 s), not one jump"
    (event,) = bench.events("placed")
    assert "fingers opened to 0.1 at 0.5/s" in event.message
    assert bench.get(K.SETTING_DOWN) is True, "a force servo beside the place is told to let go"


def test_a_place_stopped_while_setting_down_withdraws_the_notice():
    # a retry's next grasp runs a force servo again before its own place starts
    place = Place(name="place", to=TO, above_mm=0, watch=False, set_down_speed_per_s=0.05, set_down_closure=0.1)
    bench = make_bench([place])
    hand = bench.rig.hand
    hand.closure, hand.target = dict.fromkeys(hand.fingers, 0.4), dict.fromkeys(hand.fingers, 0.4)
    while bench.get(K.SETTING_DOWN) is not True and bench.ticks < 300:
        bench.tick()
    assert bench.get(K.SETTING_DOWN) is True and place.status == Status.RUNNING
    bench.root.stop(Status.INVALID)
    assert bench.get(K.SETTING_DOWN) is False


def test_without_set_down_the_place_keeps_the_grip():
    place = Place(name="place", to=TO, above_mm=0, watch=False)
    bench = make_bench([place])
    assert bench.run(300) == Status.SUCCESS
    assert not bench.rig.hand.commands, "release opens the hand, not place"
    assert bench.get(K.SETTING_DOWN) is False


def test_after_a_low_approach_it_sets_down_at_the_pick_height_and_opens_to_the_pre_shape():
    import py_trees

    from vfgrasp_bt.core.preshape import Preshape

    place = Place(name="place", to=TO, above_mm=20, watch=False)   # no set-down of its own
    bench = make_bench([place])
    py_trees.blackboard.Blackboard.set(K.GRASP_PRESHAPE, Preshape(low=True, closure=0.13, dz_mm=-4.0,
                                                                  set_down_speed_per_s=0.5))
    hand = bench.rig.hand
    hand.closure, hand.target = dict.fromkeys(hand.fingers, 0.3), dict.fromkeys(hand.fingers, 0.3)
    assert bench.run(400) == Status.SUCCESS
    assert [p for _, p, _ in bench.rig.arm.moves] == [Pose(250, 60, 46, 0), Pose(250, 60, 26, 0)]
    opening = [c["left"] for _, c in bench.rig.hand.commands]
    assert opening[-1] == pytest.approx(0.13) and min(opening) == pytest.approx(0.13)
    (event,) = bench.events("placed")
    assert event.message == ("set down at Pose(x_mm=250.0, y_mm=60.0, z_mm=26.0, r_deg=0.0) (fingers opened to 0.13 "
                             "at 0.5/s)")


# a camera looking straight down the hand's -z from 130 mm (the synthetic scene's eye-in-hand view)
DOWN_MOUNT = {"camera_in_hand": {"position_mm": [0.0, 0.0, 130.0], "look_at_mm": [0.0, 0.0, 0.0]}}


@pytest.mark.parametrize("touchdown_mm", [3.0, 0.0])
def test_the_descent_ends_where_the_item_meets_the_table_with_touchdown(touchdown_mm):
    from tests.behaviours.conftest import make_scripted_bench

    here = make_bench([]).rig.arm.pose()
    place = Place(name="place", to={"x_mm": here.x_mm, "y_mm": here.y_mm, "z_mm": here.z_mm},
                  above_mm=40, speed_mm_s=40, lower_speed_mm_s=20, touchdown_mm=touchdown_mm)
    bench = make_scripted_bench(_carry_then_place(place), config=DOWN_MOUNT)
    bench.world.table_at_z_mm = here.z_mm + 15   # the item slid 15 mm down in the grip
    assert bench.run(3000) == Status.SUCCESS
    z = bench.rig.arm.pose().z_mm
    if touchdown_mm:
        (down,) = bench.events("touchdown")
        assert here.z_mm + 9 < z < here.z_mm + 15, "stopped a few mm after the item met the table"
        assert down.values["travel_mm"] >= touchdown_mm and down.values["rose_mm"] >= 0.5 * down.values["travel_mm"]
        assert abs(down.values["above_mm"] - (z - here.z_mm)) < 1.0
    else:
        assert not bench.events("touchdown") and abs(z - here.z_mm) < 1e-6
    assert bench.events("placed")
    let_go = py_trees.blackboard.Blackboard.get(K.PLACE_LET_GO_AT)
    assert let_go is not None and abs(let_go.x_mm - here.x_mm) < 5.0, "where the item was as the fingers opened"


def test_an_item_creeping_up_in_the_grip_is_no_touchdown():
    from tests.behaviours.conftest import make_scripted_bench

    here = make_bench([]).rig.arm.pose()
    place = Place(name="place", to={"x_mm": here.x_mm, "y_mm": here.y_mm, "z_mm": here.z_mm},
                  above_mm=40, speed_mm_s=40, lower_speed_mm_s=20, touchdown_mm=3.0)
    bench = make_scripted_bench(_carry_then_place(place), config=DOWN_MOUNT)
    # 0.1 mm a frame against the descent's 0.67 mm: it rises into the hand, yet moves down with it
    bench.world.creep_mm_per_frame = 0.1
    assert bench.run(3000) == Status.SUCCESS
    assert not bench.events("touchdown")
    assert abs(bench.rig.arm.pose().z_mm - here.z_mm) < 1e-6, "descended to the place pose"


@pytest.mark.parametrize(("sink_mm_per_frame", "follows"), [(1.0, True), (6.0, False)])
def test_the_note_of_where_the_item_was_let_go_follows_it_down_while_it_sinks_with_the_pads(sink_mm_per_frame,
                                                                                          follows):
    from tests.behaviours.conftest import make_scripted_bench

    here = make_bench([]).rig.arm.pose()
    place = Place(name="place", to={"x_mm": here.x_mm, "y_mm": here.y_mm, "z_mm": here.z_mm},
                  above_mm=20, speed_mm_s=40, lower_speed_mm_s=20, set_down_speed_per_s=0.5, set_down_closure=0.0)
    bench = make_scripted_bench(_carry_then_place(place), config=DOWN_MOUNT)
    bench.world.sink_mm_per_frame = sink_mm_per_frame
    notes, depths = [], []
    original = bench.world._update

    def update():
        original()
        if bench.world.state is not None:   # the item is fed
            notes.append(py_trees.blackboard.Blackboard.get(K.PLACE_LET_GO_AT)
                         if py_trees.blackboard.Blackboard.exists(K.PLACE_LET_GO_AT) else None)
            depths.append(bench.world.state.z_m * 1000.0)

    bench.world._update = update
    assert bench.run(3000) == Status.SUCCESS
    first = next(i for i, n in enumerate(notes) if n is not None)   # the descent's end
    sunk_mm = depths[-1] - depths[first]
    assert sunk_mm > 5.0, "the item went down out of the hand as the fingers opened"
    went_down_mm = notes[first].top_mm - notes[-1].top_mm
    if follows:   # it sank with the pads: the note went down with it (the place check sees no fall)
        assert went_down_mm == pytest.approx(sunk_mm, abs=1.5)
    else:         # it dropped: the note stays where the drop began
        assert went_down_mm == pytest.approx(0.0, abs=0.5)


@pytest.mark.parametrize("touchdown_force_n", [2.0, 0.0])
def test_the_descent_ends_where_a_fingers_force_reading_rises_with_touchdown_force(touchdown_force_n):
    from tests.behaviours.conftest import make_scripted_bench

    here = make_bench([]).rig.arm.pose()
    place = Place(name="place", to={"x_mm": here.x_mm, "y_mm": here.y_mm, "z_mm": here.z_mm},
                  above_mm=40, speed_mm_s=40, lower_speed_mm_s=20, touchdown_force_n=touchdown_force_n)
    bench = make_scripted_bench(_carry_then_place(place))
    table_z = here.z_mm + 10.0
    read = bench.rig.force.read

    def pressed_into_the_right_pad():
        # a flat item that met the table tilted: the table wedges it into one pad, 1.5 N per mm lower
        out = read()
        out["right"] += 1.5 * max(0.0, table_z - bench.rig.arm.pose().z_mm)
        return out

    bench.rig.force.read = pressed_into_the_right_pad
    assert bench.run(3000) == Status.SUCCESS
    z = bench.rig.arm.pose().z_mm
    if touchdown_force_n:
        (down,) = bench.events("touchdown")
        assert down.values["finger"] == "right" and down.values["force_rise_n"] >= touchdown_force_n
        assert table_z - 3.0 < z < table_z - 1.0, "stopped once the reading rose 2 N (1.3 mm past the table)"
    else:
        assert not bench.events("touchdown") and abs(z - here.z_mm) < 1e-6
    assert bench.events("placed")


def test_after_a_low_approach_the_descent_goes_to_the_pick_height_whatever_the_touchdown_reading():
    import py_trees

    from tests.behaviours.conftest import make_scripted_bench
    from vfgrasp_bt.core.preshape import Preshape

    here = make_bench([]).rig.arm.pose()
    place = Place(name="place", to={"x_mm": here.x_mm, "y_mm": here.y_mm, "z_mm": here.z_mm + 4},
                  above_mm=40, speed_mm_s=40, lower_speed_mm_s=20, touchdown_mm=3.0)
    bench = make_scripted_bench(_carry_then_place(place), config=DOWN_MOUNT)
    # an item low between converging pads creeps up into the hand: it reads like meeting the table
    bench.world.table_at_z_mm = here.z_mm + 15
    py_trees.blackboard.Blackboard.set(K.GRASP_PRESHAPE, Preshape(low=True, closure=0.0, dz_mm=-4.0))
    assert bench.run(3000) == Status.SUCCESS
    assert not bench.events("touchdown")
    assert abs(bench.rig.arm.pose().z_mm - here.z_mm) < 1e-6, "set down at the height it was picked from"
