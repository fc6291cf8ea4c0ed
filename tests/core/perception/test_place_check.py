"""place_check: the item's spot from depth, in the world, and the judgement of a place."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from vfgrasp_bt.core.camera_mount import CameraInHand
from vfgrasp_bt.core.perception.place_check import ItemSpot, PlaceCheckSettings, item_spot, judge_place, to_world
from vfgrasp_bt.core.perception.segmentation import object_observation
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.types import Frame, Intrinsics, Pose

DOWN = CameraInHand((0.0, 0.0, 130.0))   # looking straight down the hand's -z from 130 mm
K = Intrinsics(160, 120, 100.0, 100.0, 80.0, 60.0)


def _frame_with_box(u0: int, v0: int, u1: int, v1: int, depth_mm: float, table_mm: float = 200.0):
    depth = np.full((K.height, K.width), round(table_mm * 10), np.uint16)
    depth[v0:v1, u0:u1] = round(depth_mm * 10)
    frame = Frame(np.zeros((K.height, K.width, 3), np.uint8), depth, 1e-4, K, 0.0, 0)
    mask = np.zeros((K.height, K.width), np.uint8)
    mask[v0:v1, u0:u1] = 255
    obj = object_observation(mask, (0, 0, K.width, K.height), PerceptionSettings(morph_kernel_px=1))
    return frame, obj


def test_a_flat_box_below_the_camera_is_measured_in_the_hand_frame():
    # 20 x 10 px centred 10 px right of the image centre, its top 100 mm from the camera: 1 px = 1 mm
    frame, obj = _frame_with_box(80, 55, 100, 65, 100.0)
    spot = item_spot(frame, obj, DOWN)
    assert spot is not None and spot.points == 200
    assert spot.x_mm == pytest.approx(9.5, abs=0.5) and spot.y_mm == pytest.approx(0.0, abs=0.6)
    assert spot.top_mm == pytest.approx(30.0, abs=0.1)   # 130 mm camera height - 100 mm depth


def test_without_depth_the_item_is_not_measured():
    frame, obj = _frame_with_box(80, 55, 100, 65, 100.0)
    blind = Frame(frame.color_bgr, np.zeros_like(frame.depth), 1e-4, K, 0.0, 0)
    assert item_spot(blind, obj, DOWN) is None


def test_a_hand_frame_spot_in_the_world_turns_with_the_arm():
    spot = ItemSpot(10.0, 0.0, -5.0, -20.0, 50)
    world = to_world(spot, Pose(300.0, 100.0, 40.0, 90.0))
    assert (world.x_mm, world.y_mm, world.top_mm, world.bottom_mm) == pytest.approx((300.0, 110.0, 35.0, 20.0))


S = PlaceCheckSettings(tolerance_mm=10.0, drift_mm=20.0, still_mm=2.0, rise_mm=20.0, fall_mm=8.0, upright_mm=10.0)
RELEASED_AT = Pose(300.0, 120.0, 30.0, 0.0)
HELD = ItemSpot(0.0, 0.0, -10.0, -25.0, 100)   # between the pads, its top 10 mm under the TCP


def _at(dx: float = 0.0, dy: float = 0.0, top: float = 20.0) -> ItemSpot:
    """A view after the rise (world): the item's top 20 mm above the table, as released."""
    return ItemSpot(300.0 + dx, 120.0 + dy, top, 0.0, 100)


def _released(dx: float = 0.0, dy: float = 0.0) -> ItemSpot:
    return ItemSpot(dx, dy, -10.0, -25.0, 100)


def test_an_item_standing_where_it_was_set_down_is_placed():
    v = judge_place(HELD, _released(1.0), RELEASED_AT, [_at(1.0), _at(1.2), _at(1.1)], S)
    assert v.ok and v.values["offset_mm"] == pytest.approx(1.0) and v.values["rose_mm"] == 0.0
    assert v.values["drift_mm"] == pytest.approx(0.1)


@pytest.mark.parametrize(("released", "views", "reason"), [
    (_released(), [None, None], "the item is not seen below the hand after the release"),
    (_released(), [_at(top=35.0), _at(top=35.0)],
     "the item rose 15.0 mm with the hand (it rose 20 mm): still held by a finger"),
    (_released(), [_at(0.0), _at(4.0)], "the item moved 4.0 mm while it was watched (at most 2 mm): it is rolling, "
                                        "sliding or falling"),
    (_released(dy=14.0), [_at(dy=14.0), _at(dy=14.0)],
     "the item stands 14.0 mm from where it was carried (at most 10 mm)"),
    (_released(), [_at(dx=25.0), _at(dx=25.0)], "the item moved 25.0 mm after the release (at most 20 mm)"),
    (None, [_at(dy=14.0), _at(dy=14.0)], "the item stands 14.0 mm from where it was carried (at most 10 mm)"),
])
def test_what_is_not_a_place_says_why(released, views, reason):
    v = judge_place(HELD, released, RELEASED_AT, views, S)
    assert not v.ok and v.reason == reason


def test_an_item_let_go_above_the_table_fell():
    # as the descent ended its top was 30 mm above where it stands now: the fingers let it go in the air
    high = ItemSpot(300.0, 120.0, 50.0, 30.0, 100)
    views = [_at(1.0), _at(1.0)]
    v = judge_place(HELD, _released(1.0), RELEASED_AT, views, S, let_go=high)
    assert not v.ok and v.reason == "the item fell 30.0 mm when it was let go (at most 8 mm): released above the table"
    # set down on the table, it stands as high as when it was let go, give or take its relaxing shape
    v = judge_place(HELD, _released(1.0), RELEASED_AT, views, S, let_go=replace(high, top_mm=22.0))
    assert v.ok and v.values["fell_mm"] == pytest.approx(2.0)


def test_an_item_standing_on_its_side_is_not_placed_as_it_was_picked():
    # picked lying, its top 20 mm above the table (as the views after the rise see it): lying there, it passes
    views = [_at(1.0), _at(1.0)]
    v = judge_place(HELD, _released(1.0), RELEASED_AT, views, S, lying_top_mm=18.0)
    assert v.ok and v.values["above_lying_mm"] == pytest.approx(2.0)
    # a flat item 8 mm high set down on its 20 mm edge
    v = judge_place(HELD, _released(1.0), RELEASED_AT, views, S, lying_top_mm=8.0)
    assert not v.ok and v.reason == ("the item's top stands 12.0 mm above where it would lying as it was picked "
                                     "(at most 10 mm): it stands on its side")


def test_a_frame_without_the_item_among_views_that_see_it_still_judges_on_those():
    v = judge_place(HELD, None, RELEASED_AT, [None, _at(2.0), _at(2.0)], S)
    assert v.ok and v.values["seen"] == 2 and v.values["offset_mm"] == pytest.approx(2.0)
    assert "rose_mm" not in v.values
