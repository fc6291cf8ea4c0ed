"""in_hand: the in-hand shift's measurements and closure offsets."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.in_hand import closure_shift_mm, object_x_mm, shift_offsets, shift_rate_mm_s
from vfgrasp_bt.core.types import PerFinger

FINGERS = ("left", "right")
MM_PER_PX = 0.5  # the fake camera: 200 mm deep, fx 400 px


def fake_frame(width=320, height=240, depth_mm=200):
    return SimpleNamespace(depth=np.full((height, width), depth_mm, np.uint16), depth_scale_m=0.001,
                           intrinsics=SimpleNamespace(fx=400.0, fy=400.0, ppx=width / 2, ppy=height / 2))


def fake_object(x_px, seen=True):
    mask = np.ones((10, 10), np.uint8) if seen else np.zeros((10, 10), np.uint8)
    return SimpleNamespace(mask=mask, roi=(int(x_px) - 5, 100, int(x_px) + 5, 110), centroid_px=(x_px, 105.0))


def test_object_x_mm_converts_pixels_at_the_object_depth():
    frame = fake_frame()
    assert object_x_mm(frame, fake_object(180.0)) == pytest.approx(20 * MM_PER_PX)
    assert object_x_mm(frame, fake_object(180.0, seen=False)) is None
    assert object_x_mm(fake_frame(depth_mm=0), fake_object(180.0)) is None
    assert object_x_mm(None, fake_object(180.0)) is None


def test_the_closures_measure_half_the_differential_travel():
    start = {"left": 0.3, "right": 0.3}
    assert closure_shift_mm(start, {"left": 0.35, "right": 0.25}, FINGERS, 60.0) == pytest.approx(3.0)
    assert closure_shift_mm(start, {"left": 0.35, "right": 0.35}, FINGERS, 60.0) == pytest.approx(0.0)


def test_offsets_advance_one_finger_and_retreat_the_other_on_top_of_the_first():
    offsets = shift_offsets({"left": 0.01}, 6.0, FINGERS, 60.0)
    assert isinstance(offsets, PerFinger) and offsets == pytest.approx({"left": 0.11, "right": -0.1})
    assert K.SCHEMA[K.HAND_SHIFT].resolve_type() is PerFinger


def test_the_rate_is_proportional_and_capped_both_ways():
    assert shift_rate_mm_s(2.0, 4.0, 15.0) == 8.0
    assert shift_rate_mm_s(10.0, 4.0, 15.0) == 15.0 and shift_rate_mm_s(-10.0, 4.0, 15.0) == -15.0
