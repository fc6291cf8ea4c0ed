"""item_position: the item's top and rise, its offset along the closing axis and across the pads."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vfgrasp_bt.core.camera_mount import CameraInHand
from vfgrasp_bt.core.perception.item_position import (
    RiseTracker,
    across_centre_mm,
    along_mm,
    correction_mm,
    item_top_mm,
    shifted_pose,
)
from vfgrasp_bt.core.perception.segmentation import ObjectObservation
from vfgrasp_bt.core.types import Frame, Intrinsics, Pose

W, H = 160, 120
INTR = Intrinsics(W, H, 200.0, 200.0, 80.0, 60.0)
# straight down the hand's -z from 130 mm: image x along hand +x, image up along hand +y
DOWN = CameraInHand(position_mm=(0.0, 0.0, 130.0), look_at_mm=(0.0, 0.0, 0.0))


def _frame(depth_units: np.ndarray) -> Frame:
    return Frame(np.zeros((H, W, 3), np.uint8), depth_units.astype(np.uint16), 1e-4, INTR, 0.0, 0)


def _obj(x0: int, y0: int, x1: int, y1: int) -> ObjectObservation:
    mask = np.zeros((H, W), np.uint8)
    mask[y0:y1, x0:x1] = 255
    return ObjectObservation(mask, (0, 0, W, H), np.zeros((0, 1, 2), np.int32), ((x0 + x1) / 2, (y0 + y1) / 2),
                             float((x1 - x0) * (y1 - y0)), 0.0, (x0, y0, x1 - x0, y1 - y0))


def test_the_top_is_the_highest_depth_points_in_the_hand_frame():
    depth = np.full((H, W), 1300)   # the table, 130 mm below the camera: hand z 0
    depth[40:80, 60:100] = 1100      # an item 20 mm high
    top = item_top_mm(_frame(depth), _obj(60, 40, 100, 80), DOWN)
    assert top == pytest.approx(20.0, abs=0.01)


def test_without_depth_there_is_no_top_nor_centre():
    frame, obj = _frame(np.zeros((H, W))), _obj(60, 40, 100, 80)
    assert item_top_mm(frame, obj, DOWN) is None
    assert across_centre_mm(frame, obj, DOWN, 0.3) is None
    assert along_mm(frame, obj, 10.0) == 0.0


def test_the_rise_is_the_largest_world_rise_of_the_top_since_the_first_reading():
    rise = RiseTracker()
    assert rise.update(100.0, 20.0) == 0.0
    assert rise.update(130.0, 20.0) == 30.0
    assert rise.update(130.0, -5.0) == 30.0, "the largest rise so far, not the present one"
    assert rise.top0_mm == 120.0


def test_the_centre_across_is_the_middle_of_the_top_cap():
    depth = np.full((H, W), 1300)
    depth[30:70, 60:100] = 1100      # the top, image rows 30..69: hand y +15 .. -4.5 mm at 110 mm
    depth[70:90, 60:100] = 1250      # a lower part of the item, 5 mm high: not in the cap
    obj = _obj(60, 30, 100, 90)
    centre = across_centre_mm(_frame(depth), obj, DOWN, 0.3)
    top_rows_y_mm = [-(v - 60) * 110.0 / 200.0 for v in (30, 69)]
    assert centre == pytest.approx(sum(top_rows_y_mm) / 2, abs=0.6)


def test_along_converts_pixels_at_the_median_depth():
    depth = np.full((H, W), 1000)
    assert along_mm(_frame(depth), _obj(60, 40, 100, 80), 20.0) == pytest.approx(20.0 * 0.1 / 200.0 * 1000.0)


def test_corrections_are_clamped_and_small_ones_dropped():
    assert correction_mm(22.0, 15.0, 1.0) == 15.0
    assert correction_mm(-22.0, 15.0, 1.0) == -15.0
    assert correction_mm(0.6, 15.0, 1.0) == 0.0
    assert correction_mm(-3.0, 15.0, 1.0) == -3.0


def test_a_hand_frame_shift_turns_with_the_arm():
    assert shifted_pose(Pose(300, 0, 20, 0), 5.0, 2.0) == Pose(305, 2, 20, 0)
    turned = shifted_pose(Pose(300, 0, 20, 90), 5.0, 2.0)
    assert (turned.x_mm, turned.y_mm) == pytest.approx((298.0, 5.0))
    assert turned.r_deg == 90 and math.isclose(turned.z_mm, 20)
