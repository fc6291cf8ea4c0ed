"""Ground truth's drop and place: a contact flicker at one sampled frame is not a drop, an item
falling out of the hand is, and letting go on the table is a place (drivers/sim/truth.py)."""

from __future__ import annotations

import pytest

from drivers.sim.truth import DROP_FALL_MM, DROP_FRAMES
from tests.drivers.sim.conftest import close_until_stall, lower_and_feed, move, new_cell, run_frames, squeeze
from vfgrasp_bt.core.types import FINGERS

pytestmark = pytest.mark.sim


@pytest.fixture
def carried():
    """A toy cake held firmly 50 mm above the table."""
    cell = new_cell("toy_cake")
    try:
        lower_and_feed(cell)
        contact = close_until_stall(cell, current_ma=500.0)
        squeeze(cell, contact, extra=0.08, frames=10)
        move(cell, cell.arm.pose().offset(dz_mm=50.0), speed_mm_s=100.0)
        run_frames(cell, 5)
        truth = cell.truth.ground_truth()
        assert truth["held"] and truth["lifted"] and not truth["dropped"], truth
        yield cell
    finally:
        cell.close()


def _blind_contacts(cell, frames: int, table: bool = False) -> None:
    """The next `frames` frames sample no finger contact (the table contact as `table` says),
    whatever the physics: a contact that flickers off at the sampled instant."""
    tracker = cell.truth.world.truth
    real = tracker._contacts
    tracker._contacts = lambda: ({f: False for f in FINGERS}, table)
    try:
        run_frames(cell, frames)
    finally:
        tracker._contacts = real


def test_one_frame_without_finger_contact_while_carried_is_not_a_drop(carried):
    _blind_contacts(carried, 1)
    assert not carried.truth.ground_truth()["dropped"]
    run_frames(carried, 10)
    truth = carried.truth.ground_truth()
    assert truth["held"] and not truth["dropped"] and truth["height_mm"] > 40.0, truth


def test_missing_finger_contacts_for_several_frames_off_the_table_is_a_drop(carried):
    # even without a measured fall (the item could slide off sideways): out of the fingers too long
    _blind_contacts(carried, DROP_FRAMES)
    assert carried.truth.ground_truth()["dropped"]


def test_an_item_falling_out_of_the_opened_hand_is_a_drop(carried):
    carried.hand.command({f: 0.0 for f in carried.hand.fingers})
    frames = 0
    while not carried.truth.ground_truth()["dropped"] and frames < 30:
        run_frames(carried, 1)
        frames += 1
    truth = carried.truth.ground_truth()
    assert truth["dropped"] and not truth["placed"], truth
    # it was caught falling, well before it reached the table 50 mm below
    tracker = carried.truth.world.truth
    assert tracker.fall_mm > DROP_FALL_MM or tracker.free_frames >= DROP_FRAMES
    assert truth["height_mm"] > 10.0, truth
    run_frames(carried, 30)
    truth = carried.truth.ground_truth()
    assert truth["dropped"] and not truth["placed"], "a dropped item landing on the table is not placed"


def test_letting_go_on_the_table_is_a_place_even_if_the_table_contact_flickers(carried):
    move(carried, carried.arm.pose().offset(dz_mm=-50.0), speed_mm_s=100.0)
    run_frames(carried, 3)
    carried.hand.command({f: 0.0 for f in carried.hand.fingers})
    # the instant the pads let go, the item is sampled touching nothing, not even the table
    _blind_contacts(carried, 1, table=False)
    run_frames(carried, 15)
    truth = carried.truth.ground_truth()
    assert truth["placed"] and not truth["dropped"], truth


def test_an_item_let_go_in_the_air_is_a_drop_even_if_one_end_touches_the_table(carried):
    # a long item sliding out tilted: its low end touches the table while its centre is still
    # high (measured on a sausage: the table contact 35 mm up); that is not support, not a place
    carried.hand.command({f: 0.0 for f in carried.hand.fingers})
    _blind_contacts(carried, DROP_FRAMES, table=True)
    truth = carried.truth.ground_truth()
    assert truth["dropped"] and not truth["placed"], truth
