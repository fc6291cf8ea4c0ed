"""grip_watch: the in-hand watch of a carried item: guards, lost checks and the tighten policy."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import cv2
import numpy as np
import pytest

from vfgrasp_bt.core.perception.grip_watch import GripWatch, GripWatchSettings, GuardEvent
from vfgrasp_bt.core.perception.guards import finger_object_distance_px

GRIP = {"left": 0.3, "right": 0.3}
SETTINGS = GripWatchSettings(drop_px=6.0, rotation_deg=0.0, orientation="moments", min_elongation=1.25,
                             on_detection="tighten", inward="react", tighten_step=0.03, max_tightens=2,
                             settle_frames=2, max_closure=0.98, lost_frames=3, lost_px=40.0, fall_px=6.0)


def _settings(**kw) -> GripWatchSettings:
    return dataclasses.replace(SETTINGS, **kw)


def _bar_mask(angle_deg: float, half_width_px: int) -> np.ndarray:
    mask = np.zeros((120, 160), np.uint8)
    box = cv2.boxPoints(((80.0, 60.0), (60.0, 2.0 * half_width_px), angle_deg)).astype(np.int32)
    cv2.fillConvexPoly(mask, box, 255)
    return mask


def _obs(obj_y_px: float, angle_deg: float = 0.0, half_width_px: int = 10, seen: bool = True):
    """The fingers' mean centroid at (100, 50) px, the object below it; a bar `half_width_px` wide."""
    obj = SimpleNamespace(centroid_px=(100.0, obj_y_px), orientation_deg=angle_deg,
                          mask=_bar_mask(angle_deg, half_width_px)) if seen else None
    return SimpleNamespace(obj=obj, hand=SimpleNamespace(mean_centroid_px=(100.0, 50.0)))


def test_a_steady_grip_gives_empty_verdicts():
    watch = GripWatch(SETTINGS, _obs(80.0), GRIP, "lift")
    for i in range(5):
        v = watch.update(_obs(80.0 + 0.5 * (i % 2)), 0.1 * i, 1)
        assert v.events == () and v.failure is None and not v.tightened
    assert finger_object_distance_px(_obs(80.0)) == 30.0


def test_a_slip_tightens_one_step_pauses_then_rebaselines():
    watch = GripWatch(SETTINGS, _obs(80.0), GRIP, "lift")
    v = watch.update(_obs(87.0), 1.25, 2)
    assert v.tightened and v.failure is None
    assert [e.kind for e in v.events] == ["drop_detected", "tighten"]
    detected, tighten = v.events
    assert detected.snapshot and detected.values == {"value": 7.0, "threshold": 6.0, "unit": "px"}
    assert detected.message == "object slipping: +7.00 px (threshold 6 px)"
    assert tighten.values == {"closure": 0.33, "step": 0.03} and not tighten.snapshot
    assert watch.grip == pytest.approx({"left": 0.33, "right": 0.33})
    (event,) = watch.detections
    assert event == GuardEvent("drop", 1.25, 7.0, 6.0, 2, "lift") and str(event) == "drop"
    # the settle frames: no judging, even of a further slip; then the baseline is where the item is
    assert watch.update(_obs(95.0), 1.3, 2).events == ()
    assert watch.update(_obs(95.0), 1.35, 2).events == ()
    assert watch.update(_obs(96.0), 1.4, 2).events == (), "judged from the new baseline"


def test_with_a_strain_limit_a_slip_does_not_tighten_an_item_compressed_that_far():
    watch = GripWatch(_settings(settle_frames=0), _obs(80.0), GRIP, "lift", max_strain=0.15)
    v = watch.update(_obs(87.0), 1.0, 1, strain=0.1)
    assert v.tightened, "under the limit a slip tightens as usual"
    v = watch.update(_obs(94.0), 1.1, 1, strain=0.16)
    assert not v.tightened and v.failure is None
    assert [e.kind for e in v.events] == ["drop_detected", "tighten_refused"]
    assert v.events[1].values == {"strain": 0.16, "max_strain": 0.15}
    assert watch.grip == pytest.approx({"left": 0.33, "right": 0.33}), "one step only"
    assert watch.update(_obs(101.0), 1.2, 1, strain=None).tightened, "an unmeasured strain does not block"


def test_one_detection_more_than_max_tightens_asks_for_a_regrasp():
    watch = GripWatch(_settings(settle_frames=0), _obs(80.0), GRIP, "lift")
    y = 80.0
    for _ in range(2):
        y += 7.0
        assert watch.update(_obs(y), 0.0, 1).tightened
    v = watch.update(_obs(y + 7.0), 0.0, 1)
    assert v.failure == "drop detected again after 2 tightening(s): the grip cannot hold the object"
    assert v.regrasp and not v.dropped and not v.tightened
    assert watch.grip == pytest.approx({"left": 0.36, "right": 0.36})


def test_policy_fail_and_ignore():
    v = GripWatch(_settings(on_detection="fail"), _obs(80.0), GRIP, "place").update(_obs(73.0), 0.0, 1)
    assert v.failure == "drop detected during the place (-7.00 px)" and not v.regrasp
    watch = GripWatch(_settings(on_detection="ignore"), _obs(80.0), GRIP, "lift")
    v = watch.update(_obs(73.0), 0.0, 1)
    assert [e.kind for e in v.events] == ["drop_detected"] and v.failure is None and watch.grip == GRIP


def test_an_inward_reading_is_only_noted_with_inward_note():
    watch = GripWatch(_settings(inward="note"), _obs(80.0), GRIP, "lift")
    v = watch.update(_obs(73.0), 0.0, 1)
    assert [e.kind for e in v.events] == ["drop_detected"] and not v.tightened
    assert watch.update(_obs(87.0), 0.0, 1).tightened, "outward still tightens"


def test_lost_from_view_for_lost_frames_is_a_drop():
    watch = GripWatch(SETTINGS, _obs(80.0), GRIP, "lift")
    assert watch.update(_obs(0.0, seen=False), 0.0, 1).failure is None
    assert watch.update(_obs(0.0, seen=False), 0.0, 1).failure is None
    v = watch.update(_obs(0.0, seen=False), 0.0, 1)
    assert v.failure == "object lost from view for 3 frames during the lift"
    assert v.regrasp and v.dropped and v.events[0].kind == "object_lost" and v.events[0].snapshot


def test_far_from_where_it_was_held_is_a_drop():
    watch = GripWatch(_settings(drop_px=0.0), _obs(80.0), GRIP, "lift")
    v = watch.update(_obs(121.0), 0.0, 1)
    assert v.failure == "object left the fingers during the lift: +41.0 px from where it was held (limit 40 px)"
    assert v.dropped and v.events[0].values == {"value": 41.0}


def test_a_fall_in_the_unguarded_final_descent_fails_and_never_tightens():
    watch = GripWatch(SETTINGS, _obs(80.0), GRIP, "place")
    assert watch.update(_obs(77.0), 0.0, 2, watch_guards=False).failure is None, \
        "the table pushing the item up into the hand is not a fall"
    v = watch.update(_obs(86.0), 0.1, 2, watch_guards=False)
    assert v.failure == "object fell out of the fingers during the place: +9.0 px in one frame (limit 6 px)"
    assert v.dropped and not v.tightened
    assert watch.grip == GRIP


def test_the_rotation_guard_judges_an_elongated_item_and_follows_a_round_one():
    watch = GripWatch(_settings(drop_px=0.0, rotation_deg=8.0), _obs(80.0, 10.0, 5), GRIP, "lift")
    v = watch.update(_obs(80.0, 20.0, 5), 0.0, 1)
    assert [e.kind for e in v.events] == ["rotation_detected", "tighten"]
    assert v.events[0].values["unit"] == "deg" and v.events[0].values["value"] == pytest.approx(10.0, abs=1.5)
    round_watch = GripWatch(_settings(drop_px=0.0, rotation_deg=8.0), _obs(80.0, 10.0, 29), GRIP, "lift")
    assert round_watch.update(_obs(80.0, 40.0, 29), 0.0, 1).events == (), "a nearly round region's axis is noise"
