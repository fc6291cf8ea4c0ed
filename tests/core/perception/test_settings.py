from __future__ import annotations

import dataclasses

import pytest

from vfgrasp_bt.core import units
from vfgrasp_bt.core.errors import ParameterError
from vfgrasp_bt.core.params import params_of
from vfgrasp_bt.core.perception.ifg import IfGThresholds
from vfgrasp_bt.core.perception.settings import PerceptionSettings


@pytest.mark.parametrize("cls", [PerceptionSettings, IfGThresholds])
def test_every_field_declares_unit_range_and_doc(cls):
    for name, p in params_of(cls).items():
        assert units.known(p.unit), name
        assert p.doc, name
        assert p.range is not None, name
        assert p.required or p.coerce(p.default) == p.default, name


def test_the_squeeze_thresholds_have_no_default():
    assert all(p.required for p in params_of(IfGThresholds).values())
    with pytest.raises(TypeError):
        IfGThresholds()  # type: ignore[call-arg]


def test_out_of_range_value_is_a_clear_error():
    with pytest.raises(ParameterError, match=r"^contact_tolerance_px: 40 px is above the maximum 30 px$"):
        PerceptionSettings(contact_tolerance_px=40)
    with pytest.raises(ParameterError, match=r"^ifg2: -1 px is below the minimum 0 px$"):
        IfGThresholds(ifg1=2.0, ifg2=-1.0, ifg3=0.8, ifg4=0.15)


def test_depth_window_must_be_ordered():
    with pytest.raises(ParameterError, match="depth_max_mm: 50 mm must exceed depth_min_mm 70 mm"):
        PerceptionSettings(depth_max_mm=50.0)


def test_settings_are_frozen():
    s = PerceptionSettings()
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.track_points = 5  # type: ignore[misc]
