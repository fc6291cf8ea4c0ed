"""The stages' shared helpers: perception settings from the blackboard, finger closures."""

from __future__ import annotations

import dataclasses

import py_trees
import pytest
from py_trees.common import Status

from behaviours._common import DEFAULT_SETTINGS, as_settings, closures, fmt_closures, settings_of
from behaviours.base import VfBehaviour
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.types import FingerState, HandState


class Reader(VfBehaviour):
    """Test helper: reads the perception settings when present."""

    tag = ""
    optional_reads = (K.PERCEPTION_SETTINGS,)

    def update(self) -> Status:
        return Status.SUCCESS


def test_none_gives_the_defaults():
    assert as_settings(None) is DEFAULT_SETTINGS
    assert DEFAULT_SETTINGS == PerceptionSettings()


def test_an_instance_is_used_as_is():
    s = dataclasses.replace(PerceptionSettings(), background_frames=9)
    assert as_settings(s) is s


def test_a_mapping_sets_known_fields_and_ignores_others():
    s = as_settings({"background_frames": 7, "diff_threshold_grey": 30.0, "not_a_field": 1})
    assert (s.background_frames, s.diff_threshold_grey) == (7, 30.0)
    assert dataclasses.replace(s, background_frames=5, diff_threshold_grey=18.0) == PerceptionSettings()


def test_anything_else_is_refused_with_its_type():
    with pytest.raises(TypeError, match=r"^perception settings must be a mapping or PerceptionSettings, got list$"):
        as_settings([1, 2])


def test_settings_of_reads_the_blackboard_or_falls_back_to_defaults():
    b = Reader(name="reader")
    assert settings_of(b) is DEFAULT_SETTINGS
    py_trees.blackboard.Blackboard.set(K.PERCEPTION_SETTINGS, {"background_frames": 3})
    assert settings_of(b).background_frames == 3
    mine = dataclasses.replace(PerceptionSettings(), background_frames=11)
    py_trees.blackboard.Blackboard.set(K.PERCEPTION_SETTINGS, mine)
    assert settings_of(b) is mine


def test_closures_from_a_hand_state_in_finger_order():
    state = HandState({"left": FingerState(0.25), "right": FingerState(0.5, 120.0)}, 1.0)
    got = closures(state, ("right", "left"))
    assert got == {"right": 0.5, "left": 0.25} and list(got) == ["right", "left"]
    assert all(isinstance(v, float) for v in got.values())


def test_closures_without_a_state_are_open():
    assert closures(None, ("left", "right")) == {"left": 0.0, "right": 0.0}


def test_closures_for_an_unknown_finger_raise():
    with pytest.raises(KeyError, match="thumb"):
        closures(HandState({"left": FingerState(0.1)}), ("thumb",))


def test_fmt_closures_three_decimals_in_order():
    assert fmt_closures({"left": 0.12345, "right": 1}) == "left 0.123, right 1.000"
    assert fmt_closures({}) == ""
