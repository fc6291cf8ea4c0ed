"""The simulated servo's current <-> tendon force model (XM430-like numbers from its docstring)."""

from __future__ import annotations

import pytest

from drivers.sim.servo import ServoModel


def test_documented_operating_points():
    s = ServoModel()
    assert s.tendon_force_n(150.0) == pytest.approx(5.7, abs=0.05)
    assert s.tendon_force_n(350.0) == pytest.approx(16.1, abs=0.1)
    assert s.tendon_force_n(1000.0) == pytest.approx(50.0, abs=0.2)


def test_no_load_current_gives_no_force_and_the_model_inverts():
    s = ServoModel()
    assert s.tendon_force_n(0.0) == 0.0 and s.tendon_force_n(s.no_load_ma) == 0.0
    for ma in (60.0, 150.0, 420.0, 1200.0):
        assert s.current_ma(s.tendon_force_n(ma)) == pytest.approx(ma)
    assert s.current_ma(-10.0) == s.current_ma(10.0), "a pulling tendon draws current either sign"
