"""ramp: closures moving at a set speed towards per-finger limits, closing or opening."""

from __future__ import annotations

import pytest

from vfgrasp_bt.core.ramp import ClosureRamp
from vfgrasp_bt.core.types import PerFinger


def test_closing_moves_by_speed_times_cell_time_and_stops_at_each_limit():
    ramp = ClosureRamp({"left": 0.2, "right": 0.3}, {"left": 0.5, "right": 0.35}, 0.1, now_s=1.0)
    assert ramp.advance(1.0) == {"left": 0.2, "right": 0.3}, "no time, no step"
    assert ramp.advance(2.0) == pytest.approx({"left": 0.3, "right": 0.35})
    assert not ramp.at_limit
    got = ramp.advance(10.0)
    assert isinstance(got, PerFinger) and got == {"left": 0.5, "right": 0.35}
    assert ramp.at_limit


def test_time_going_backwards_does_not_move_the_fingers():
    ramp = ClosureRamp({"left": 0.2}, {"left": 0.9}, 0.5, now_s=2.0)
    assert ramp.advance(1.5) == {"left": 0.2}
    assert ramp.advance(2.0) == pytest.approx({"left": 0.45})


def test_opening_goes_down_to_the_limit_never_past_it():
    ramp = ClosureRamp({"left": 0.4, "right": 0.38}, {"left": 0.1, "right": 0.1}, 0.5, now_s=0.0, closing=False)
    assert ramp.advance(0.2) == pytest.approx({"left": 0.3, "right": 0.28})
    assert not ramp.at_limit
    assert ramp.advance(5.0) == {"left": 0.1, "right": 0.1} and ramp.at_limit


def test_a_closing_ramp_past_its_limit_is_taken_back_to_it():
    # a contact closure beyond the absolute limit: the ramp holds the limit, it does not close on
    ramp = ClosureRamp({"left": 0.99}, {"left": 0.98}, 0.04, now_s=0.0)
    assert ramp.at_limit
    assert ramp.advance(0.1) == {"left": 0.98}


def test_the_closure_is_a_snapshot():
    ramp = ClosureRamp({"left": 0.2}, {"left": 0.9}, 1.0, now_s=0.0)
    before = ramp.closure
    ramp.advance(0.1)
    assert before == {"left": 0.2} and ramp.closure == pytest.approx({"left": 0.3})
