"""colour_model: HSV clusters of the object's pixels, hue runs on the circle, refusals."""

from __future__ import annotations

import numpy as np
import pytest

from vfgrasp_bt.core.errors import PerceptionError
from vfgrasp_bt.core.perception.colour_model import HsvRange, ObjectModel, _circular_runs


def test_model_overlapping_the_hand_range_is_a_clear_error(settings):
    px = np.zeros((500, 3), np.uint8)
    px[:] = (110, 200, 150)  # inside the hand's range
    expected = (r"^the object's colour \(H 106\.\.114 S 175\.\.225 V 125\.\.175, 100% of its pixels\) "
                r"overlaps the hand's HSV range \(95, 120, 50\)\.\.\(130, 255, 255\): "
                r"the hand cannot be told from the object$")
    with pytest.raises(PerceptionError, match=expected):
        ObjectModel.from_pixels(px, settings)


def test_colour_matching_the_empty_scene_is_a_clear_error(settings):
    px = np.full((100, 3), (20, 100, 100), np.uint8)
    with pytest.raises(PerceptionError, match="can be told from the empty scene"):
        ObjectModel.from_pixels(px, settings, background_hsv=px.copy())


def test_circular_runs_join_across_the_wrap():
    active = np.zeros(180, bool)
    active[[178, 179, 0, 1, 50, 51]] = True
    assert _circular_runs(active) == [(50, 51), (178, 1)]
    assert _circular_runs(np.ones(180, bool)) == [(0, 179)]
    assert _circular_runs(np.zeros(180, bool)) == []


def test_hsv_range_wrap_contains():
    r = HsvRange(175, 5, 50, 255, 50, 255)
    px = np.array([[177, 100, 100], [2, 100, 100], [90, 100, 100], [2, 10, 100]], np.uint8)
    assert r.contains(px).tolist() == [True, True, False, False]
