"""turn: the object's turn about the hand's z axis, from its principal axis or its tracked texture."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from vfgrasp_bt.core.camera_mount import CameraInHand
from vfgrasp_bt.core.perception.geometry import axis_angle_diff_deg, region_moments
from vfgrasp_bt.core.perception.segmentation import ObjectObservation
from vfgrasp_bt.core.perception.turn import AxisTurn, TurnTracker, rigid_turn_deg
from vfgrasp_bt.core.types import Frame, Intrinsics

W, H = 320, 240
CENTRE = (160.0, 120.0)
RADIUS_PX = 50
INTR = Intrinsics(W, H, 300.0, 300.0, 160.0, 120.0)
# straight down the hand's -z: image x along hand +x, image up along hand +y (seen from above)
DOWN = CameraInHand(position_mm=(0.0, 0.0, 130.0), look_at_mm=(0.0, 0.0, 0.0))


def _texture(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = np.full((H, W, 3), 90, np.uint8)
    disc = np.zeros((H, W), np.uint8)
    cv2.circle(disc, (int(CENTRE[0]), int(CENTRE[1])), RADIUS_PX + 12, 255, -1)
    img[disc > 0] = (60, 170, 220)
    for _ in range(160):  # dark dots on the item: corners to track
        x, y = rng.uniform(-RADIUS_PX - 10, RADIUS_PX + 10, 2)
        if x * x + y * y < (RADIUS_PX + 8) ** 2:
            cv2.circle(img, (int(CENTRE[0] + x), int(CENTRE[1] + y)), int(rng.integers(1, 3)), (20, 60, 90), -1)
    return cv2.GaussianBlur(img, (3, 3), 0)


def _frame(texture: np.ndarray, angle_deg: float, index: int) -> tuple[Frame, ObjectObservation]:
    """The item turned counter-clockwise on screen by `angle_deg` about its centre, at 130 mm."""
    m = cv2.getRotationMatrix2D(CENTRE, angle_deg, 1.0)
    color = cv2.warpAffine(texture, m, (W, H), borderMode=cv2.BORDER_REPLICATE)
    depth = np.full((H, W), 1300, np.uint16)  # 0.13 m at 1e-4 m per unit
    frame = Frame(color, depth, 1e-4, INTR, index / 30.0, index)
    mask = np.zeros((H, W), np.uint8)
    cv2.circle(mask, (int(CENTRE[0]), int(CENTRE[1])), RADIUS_PX, 255, -1)
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    obj = ObjectObservation(mask, (0, 0, W, H), contours[0], CENTRE, float((mask > 0).sum()), 0.0,
                            (110, 70, 100, 100))
    return frame, obj


def test_rigid_turn_of_points():
    a = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -2.0]])
    t = np.radians(12.0)
    r = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
    assert rigid_turn_deg(a, a @ r.T + [5.0, -3.0]) == pytest.approx(12.0)


def test_a_round_item_turning_is_followed_in_the_hand_frame():
    # a round item has no principal axis to read; its texture still says how far it turned
    texture = _texture()
    tracker = TurnTracker(DOWN)
    tracker.start(*_frame(texture, 0.0, 0))
    for i in range(1, 6):
        turn = tracker.update(*_frame(texture, 2.0 * i, i))
    assert turn == pytest.approx(10.0, abs=0.5), "counter-clockwise seen from above is positive"
    assert tracker.frames_used == 5


def test_a_standing_item_reads_no_turn_and_a_missing_one_adds_nothing():
    texture = _texture(1)
    tracker = TurnTracker(DOWN)
    tracker.start(*_frame(texture, 0.0, 0))
    for i in range(1, 6):
        turn = tracker.update(*_frame(texture, 0.0, i))
    assert abs(turn) < 0.2
    frame, _ = _frame(texture, 0.0, 6)
    assert tracker.update(frame, None) == turn


def test_seen_from_below_the_sign_follows_the_hand_frame():
    # the same image turn seen by a camera looking up the hand's +z is a clockwise turn from above
    up = CameraInHand(position_mm=(0.0, 0.0, -130.0), look_at_mm=(0.0, 0.0, 0.0))
    texture = _texture(2)
    tracker = TurnTracker(up)
    tracker.start(*_frame(texture, 0.0, 0))
    for i in range(1, 4):
        turn = tracker.update(*_frame(texture, 3.0 * i, i))
    assert turn == pytest.approx(-9.0, abs=0.5)


def test_update_before_start_is_an_error():
    frame, obj = _frame(_texture(), 0.0, 0)
    with pytest.raises(RuntimeError):
        TurnTracker(DOWN).update(frame, obj)


def _bar(angle_deg: float, half_length_px: int = 40, half_width_px: int = 10) -> ObjectObservation:
    """A bar whose long axis is at `angle_deg` in image coordinates (x right, y down)."""
    mask = np.zeros((H, W), np.uint8)
    box = cv2.boxPoints((CENTRE, (2 * half_length_px, 2 * half_width_px), angle_deg)).astype(np.int32)
    cv2.fillConvexPoly(mask, box, 255)
    area, cx, cy, orientation = region_moments(mask)
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    return ObjectObservation(mask, (0, 0, W, H), contours[0], (cx, cy), area, orientation, (0, 0, W, H))


def test_the_axis_turn_of_an_elongated_region_unwraps_across_180_deg():
    frame, _ = _frame(_texture(), 0.0, 0)
    turn = AxisTurn(min_elongation=1.25)
    turn.start(frame, _bar(85.0))
    assert turn.update(frame, _bar(95.0)) == pytest.approx(10.0, abs=1.0), "an axis at 95 deg is one at -85 deg"
    assert turn.update(frame, _bar(80.0)) == pytest.approx(-5.0, abs=1.0)


def test_a_nearly_round_region_is_not_judged_and_becomes_the_new_baseline():
    frame, obj = _frame(_texture(), 0.0, 0)
    turn = AxisTurn(min_elongation=1.25)
    turn.start(frame, _bar(0.0))
    assert turn.update(frame, obj) is None, "a disc has no axis to read"
    round_axis = obj.orientation_deg
    assert turn.angle0_deg == round_axis
    assert turn.update(frame, _bar(30.0)) == pytest.approx(axis_angle_diff_deg(30.0, round_axis), abs=1.0)
