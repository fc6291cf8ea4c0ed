from __future__ import annotations

import dataclasses

import pytest

from vfgrasp_bt.core import units
from vfgrasp_bt.core.errors import ParameterError
from vfgrasp_bt.core.perception.ifg import IfGThresholds
from vfgrasp_bt.core.perception.settings import PerceptionSettings


@pytest.mark.parametrize("cls", [PerceptionSettings, IfGThresholds])
def test_every_field_declares_unit_range_and_doc(cls):
    for f in dataclasses.fields(cls):
        md = f.metadata
        assert units.known(md["unit"]), f.name
        assert md["doc"], f.name
        lo, hi = md["range"]
        default = f.default
        assert lo is None or default >= lo, f.name
        assert hi is None or default <= hi, f.name


def test_out_of_range_value_is_a_clear_error():
    with pytest.raises(ParameterError, match=r"^contact_tolerance_px: 40 px is above the maximum 30 px$"):
        PerceptionSettings(contact_tolerance_px=40)
    with pytest.raises(ParameterError, match=r"^ifg2: -1 px is below the minimum 0 px$"):
        IfGThresholds(ifg2=-1.0)


def test_depth_window_must_be_ordered():
    with pytest.raises(ParameterError, match="depth_max_mm: 50 mm must exceed depth_min_mm 70 mm"):
        PerceptionSettings(depth_max_mm=50.0)


def test_settings_are_frozen():
    s = PerceptionSettings()
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.track_points = 5  # type: ignore[misc]
