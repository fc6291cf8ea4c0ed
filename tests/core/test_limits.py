"""limits: every field of Limits declares its unit, range and doc, and its default is valid."""

from __future__ import annotations

import dataclasses

import pytest

from vfgrasp_bt.core import units
from vfgrasp_bt.core.errors import ParameterError
from vfgrasp_bt.core.limits import Limits
from vfgrasp_bt.core.params import params_of


def test_every_limit_is_declared_with_unit_and_doc_and_a_valid_default():
    decl = params_of(Limits)
    assert list(decl) == [f.name for f in dataclasses.fields(Limits)]
    for name, p in decl.items():
        assert p.unit and units.known(p.unit) and p.doc, name
        assert not p.required, name
        assert p.coerce(p.default) == getattr(Limits(), name), name


def test_units_and_ranges():
    decl = params_of(Limits)
    assert {k: p.unit for k, p in decl.items()} == {
        "max_closure": "1", "min_closure": "1", "max_current_ma": "mA", "max_grip_force_n": "N",
        "max_closure_speed_per_s": "1/s",
        "max_arm_speed_mm_s": "mm/s", "max_arm_accel_mm_s2": "mm/s^2", "workspace_min_mm": "mm",
        "workspace_max_mm": "mm"}
    assert decl["max_current_ma"].coerce("0.4 A") == 400.0
    with pytest.raises(ParameterError, match=r"^max_closure: 1.5 is above the maximum 1$"):
        decl["max_closure"].coerce(1.5)
    with pytest.raises(ParameterError, match=r"^workspace_min_mm: expected 3 values in mm, got 2$"):
        decl["workspace_min_mm"].coerce([0, 0])
    assert decl["workspace_max_mm"].coerce([1, 2, "3 cm"]) == (1.0, 2.0, 30.0)


def test_the_defaults_are_a_consistent_envelope():
    lim = Limits()
    assert lim.min_closure < lim.max_closure
    assert all(lo < hi for lo, hi in zip(lim.workspace_min_mm, lim.workspace_max_mm, strict=True))
