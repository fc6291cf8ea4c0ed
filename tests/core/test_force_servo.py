"""force_servo: the PI law per finger, its plant gain, feed-forward, anti-windup and bookkeeping."""

from __future__ import annotations

import pytest

from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.force_servo import (
    ForceServo,
    ServoSettings,
    ServoState,
    acted_force,
    handed_over,
    plant_gain_n_per_closure,
)
from vfgrasp_bt.core.types import PerFinger

FINGERS = ("left", "right")


def settings(**given) -> ServoSettings:
    values = {"kp": 0.3, "ki": 8.0, "feedforward": 0.0, "tolerance": 0.1, "settle_ticks": 3, "max_closure": 0.98,
              "lost_s": 0.4, **given}
    return ServoSettings(**values)


def servo(base=0.3, floor=0.25, plant=60.0, plant_known=True, **given) -> ForceServo:
    return ForceServo(settings(**given), dict.fromkeys(FINGERS, base), dict.fromkeys(FINGERS, floor), plant,
                      plant_known)


def both(v: float) -> dict[str, float]:
    return dict.fromkeys(FINGERS, v)


def test_the_plant_is_the_item_in_series_with_the_hand():
    # both fingers close: 2 x 0.5 N/mm x 60 mm per closure = 60 N per closure, in series with 100
    assert plant_gain_n_per_closure(0.5, 60.0, 100.0) == pytest.approx(1.0 / (1.0 / 60.0 + 1.0 / 100.0))
    assert plant_gain_n_per_closure(None, 60.0, 100.0) == 100.0
    assert plant_gain_n_per_closure(0.0, 60.0, 100.0) == 100.0


def test_each_finger_acts_on_its_own_reading_or_the_larger_one():
    forces = {"left": 0.2, "right": 1.0}
    assert acted_force(forces, FINGERS, "each") == {"left": 0.2, "right": 1.0}
    assert acted_force(forces, FINGERS, "max") == {"left": 1.0, "right": 1.0}
    assert acted_force({}, FINGERS, "max") == {"left": 0.0, "right": 0.0}


def test_a_recent_servo_on_the_same_fingers_hands_over():
    state = ServoState(1.0, True, True, 0.7, PerFinger(both(0.0)), PerFinger(both(0.4)), 25.0)
    assert handed_over(state, 1.1, 0.2, FINGERS)
    assert not handed_over(state, 1.5, 0.2, FINGERS), "stale"
    assert not handed_over(state, 1.1, 0.0, FINGERS), "handoff off"
    assert not handed_over(None, 1.1, 0.2, FINGERS)
    one = ServoState(1.0, True, True, 0.7, PerFinger(left=0.0), PerFinger(left=0.4), 25.0)
    assert not handed_over(one, 1.1, 0.2, FINGERS), "not every finger"


def test_pi_step_is_normalised_by_the_plant_gain():
    law = servo()
    step = law.step(0.1, 0.05, 1.0, both(0.4), {})
    e = 0.6
    assert step.error_n == pytest.approx(both(e))
    assert step.command == pytest.approx(both(0.3 + (0.3 * e + 8.0 * e * 0.05) / 60.0))
    assert law.integral["left"] == pytest.approx(e * 0.05)


def test_feedforward_preloads_the_integral_once():
    law = servo(feedforward=0.8)
    first = law.step(0.0, 0.0, 1.0, both(0.0), {})
    assert first.command["left"] - 0.3 == pytest.approx((0.3 * 1.0 + 0.8 * 1.0) / 60.0)
    assert law.preload is False
    assert servo(feedforward=0.8, plant_known=False).preload is False, "no plant model: no step"
    assert servo(feedforward=0.8, ki=0.0).preload is False


def test_anti_windup_stops_integrating_at_the_limits_and_commands_stay_inside():
    law = servo(max_closure=0.31)
    for t in range(5):
        step = law.step(0.1 * t, 0.1, 5.0, both(0.0), {})
        assert step.command == pytest.approx(both(0.31))
    assert law.integral == both(0.0), "the command was clamped every step"
    low = servo(base=0.3, floor=0.29)
    assert low.step(0.0, 0.1, 0.0, both(5.0), {}).command == pytest.approx(both(0.29))


def test_a_shift_moves_the_base_and_the_floor_of_the_retreating_finger():
    law = servo(base=0.3, floor=0.3)
    step = law.step(0.0, 0.0, 1.0, both(1.0), {"left": 0.05, "right": -0.05})
    assert step.command == pytest.approx({"left": 0.35, "right": 0.25})


def test_settles_after_settle_ticks_on_target_and_restarts_the_count():
    law = servo()
    flags = [law.step(0.1 * t, 0.1, 1.0, both(1.05), {}).settled_now for t in range(4)]
    assert flags == [False, False, True, False] and law.settled_s == pytest.approx(0.2)
    law.restart_settling()
    assert law.on_target == 0
    off = law.step(0.5, 0.1, 1.0, both(0.5), {})
    assert not off.on_target and not off.settled_now and law.on_target == 0


def test_a_finger_at_the_limit_with_under_half_the_target_is_lost_after_lost_s():
    law = servo(max_closure=0.3, base=0.3)
    steps = [law.step(0.1 * t, 0.1, 2.0, both(0.5), {}) for t in range(6)]
    assert all(s.starving == FINGERS for s in steps)
    assert [s.lost for s in steps] == [False, False, False, False, True, True]
    found = law.step(0.6, 0.1, 2.0, both(2.0), {})
    assert found.starving == () and not found.lost and law.starved_since is None


def test_state_is_the_blackboard_value():
    law = servo()
    step = law.step(1.0, 0.1, 1.0, both(1.0), {})
    state = law.state(1.0, 1.0, step)
    assert state == ServoState(1.0, False, True, 1.0, step.error_n, step.command, 60.0)
    assert K.SCHEMA[K.FORCE_SERVO].resolve_type() is ServoState
    assert K.SCHEMA[K.FORCE_TARGET].resolve_type() is PerFinger and K.SCHEMA[K.FORCE_N].resolve_type() is PerFinger


def test_a_command_held_back_below_the_tree_does_not_wind_the_integral_up():
    """Back-calculation: told what the hand was sent, the servo continues from there; without it the
    integral keeps growing against the limit and the command jumps once the limit lets go."""
    held, free = servo(), servo()
    for k in range(20):
        for s in (held, free):
            s.step(0.1 * k, 1 / 30, 2.0, both(0.5), {})
        held.sent(both(0.31))   # a grip limit keeps both fingers at 0.31
    assert held.command == pytest.approx(both(0.31))
    after_held = held.step(2.0, 1 / 30, 2.0, both(0.5), {}).command
    after_free = free.step(2.0, 1 / 30, 2.0, both(0.5), {}).command
    # one step's worth past where it was held, not the wound-up integral
    assert after_held["left"] - 0.31 < 0.1 * (after_free["left"] - 0.3)
    held.sent(both(0.9))   # a command above the law's is not the servo's doing: ignored
    assert held.command == after_held
