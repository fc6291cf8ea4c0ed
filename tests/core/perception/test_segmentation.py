"""segmentation: the hand split into fingers, the object's region from its mask."""

from __future__ import annotations

import numpy as np
import pytest

from vfgrasp_bt.core.perception.segmentation import largest_filled_contour, object_observation, observe_hand_full


def test_hand_split_into_fingers_matches_the_truth(scene, settings):
    frame, truth = scene.render_with_truth(0.3, None)
    hand = observe_hand_full(frame, settings)
    for name in ("left", "right"):
        ys, xs = np.nonzero(truth.finger_masks[name])
        assert hand[name].area_px == len(xs)
        assert hand[name].centroid_px == pytest.approx((xs.mean(), ys.mean()))
    assert hand["left"].centroid_px[0] < hand["right"].centroid_px[0]
    assert hand.area_px == hand["left"].area_px + hand["right"].area_px


def test_the_object_region_is_the_largest_one_filled_in_frame_coordinates(settings):
    mask = np.zeros((60, 80), np.uint8)
    mask[10:40, 20:50] = 255
    mask[20:25, 30:35] = 0          # a hole: filled
    mask[50:54, 70:74] = 255        # a smaller region: not the object
    obs = object_observation(mask, (100, 200, 180, 260), settings)
    assert obs is not None
    assert obs.area_px == pytest.approx(30 * 30, rel=0.1)
    assert obs.bbox == (120, 210, 30, 30)
    assert obs.centroid_px == pytest.approx((134.5, 224.5), abs=0.6)
    assert obs.full_mask((300, 200))[224, 132] == 255, "the hole is filled"


def test_no_region_of_the_least_area_is_none():
    mask = np.zeros((20, 20), np.uint8)
    mask[5:8, 5:8] = 255
    assert largest_filled_contour(mask, 50.0) is None
    assert largest_filled_contour(np.zeros((20, 20), np.uint8), 0.0) is None
