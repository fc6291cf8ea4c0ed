"""drivers.guard: every hand and arm command is clamped to the recipe's limits, and counted."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.guard import CurrentCap, GuardedArm, GuardedHand
from drivers.mock import ManualClock, MockArm
from tests.drivers.recording_hand import RecordingHand
from vfgrasp_bt.core.limits import Limits
from vfgrasp_bt.core.types import Pose

LIMITS = Limits(max_closure=0.8, min_closure=0.1, max_current_ma=400.0, max_closure_speed_per_s=1.0,
                max_arm_speed_mm_s=200.0, workspace_min_mm=(-100.0, -50.0, 10.0),
                workspace_max_mm=(300.0, 50.0, 200.0))


def guarded_hand(limits: Limits = LIMITS) -> tuple[GuardedHand, RecordingHand, ManualClock]:
    clock = ManualClock()
    inner = RecordingHand(clock)
    return GuardedHand(inner, limits, clock), inner, clock


def test_closure_range_clamps_and_counts():
    g, inner, clock = guarded_hand(Limits(max_closure=0.8, min_closure=0.1, max_closure_speed_per_s=1e6))
    g.command({"left": 0.95, "right": 0.5})
    clock.advance(1.0)
    g.command({"left": -0.2, "right": 0.05})
    assert [c for _, c in inner.received] == [{"left": 0.8, "right": 0.5}, {"left": 0.1, "right": 0.1}]
    assert g.clamps == {"max_closure": 1, "min_closure": 2}


def test_closure_rate_clamp_from_the_hand_state():
    g, inner, clock = guarded_hand()
    clock.advance(1.0)
    # First command: from the measured state (0, taken into the range: 0.1), over the 1 ms floor.
    g.command({"left": 0.5, "right": 0.5})
    assert inner.received[-1][1] == {"left": pytest.approx(0.101), "right": pytest.approx(0.101)}
    clock.advance(0.1)
    g.command({"left": 0.5, "right": 0.05})
    assert inner.received[-1][1] == {"left": pytest.approx(0.201), "right": pytest.approx(0.1)}
    assert g.clamps["max_closure_speed_per_s"] == 3
    assert g.clamps["min_closure"] == 1
    clock.advance(1.0)
    g.command({"left": 0.5})  # within the allowed step: passes unchanged
    assert inner.received[-1][1] == {"left": 0.5}
    assert g.clamps["max_closure_speed_per_s"] == 3


def test_several_commands_in_one_cycle_do_not_add_up():
    g, inner, clock = guarded_hand()
    g.command({"left": 0.1, "right": 0.1})
    clock.advance(1.0)
    g.command({"left": 0.2, "right": 0.2})
    clock.advance(0.05)
    for _ in range(20):  # the same tick: each was allowed another 50 ms of travel before the fix
        g.command({"left": 0.8})
    assert inner.received[-1][1]["left"] == pytest.approx(0.25)
    assert all(c["left"] <= 0.25 + 1e-12 for _, c in inner.received)


def test_hold_open_relax_reset_the_rate_reference():
    g, inner, clock = guarded_hand()
    inner.closure = {"left": 0.6, "right": 0.6}  # moved by something else
    g.command({"left": 0.6, "right": 0.6})
    assert inner.received[-1][1] == {"left": 0.6, "right": 0.6}
    g.open()
    g.flush()
    for _ in range(100):
        inner.step(0.05)
    clock.advance(5.0)
    g.command({"left": 0.6})  # after open the reference is the measured state again, not 0.6
    assert inner.received[-1][1]["left"] == pytest.approx(0.101)  # state 0 -> into the range, then 1 ms
    g.hold()
    g.relax()
    assert inner.mode == "relaxed" and inner.resets == [5.0]


def test_a_hand_beyond_max_closure_is_brought_back_at_once():
    # Range first: squeezing on above max_closure at the rate limit was possible before the fix.
    g, inner, clock = guarded_hand()
    inner.closure = {"left": 0.95, "right": 0.5}
    clock.advance(1.0)
    g.command({"left": 0.9, "right": 0.5})
    assert inner.received[-1][1] == {"left": 0.8, "right": 0.5}


def test_current_limit_clamp():
    g, inner, _ = guarded_hand()
    g.set_current_limit_ma(900.0)
    g.set_current_limit_ma(150.0)
    assert [c for _, c in inner.current_limits] == [400.0, 150.0]
    assert g.clamps == {"max_current_ma": 1}


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_hand_values_are_refused(bad):
    g, inner, _ = guarded_hand()
    with pytest.raises(ValueError) as e:
        g.command({"left": 0.5, "right": bad})
    assert str(e.value) == f"hand command refused: closure {bad} for finger 'right' is not a finite number"
    with pytest.raises(ValueError) as e:
        g.set_current_limit_ma(bad)
    assert str(e.value) == f"hand current limit refused: {bad} mA is not a finite number >= 0"
    assert inner.received == [] and inner.current_limits == []


def test_negative_current_is_refused():
    g, inner, _ = guarded_hand()
    with pytest.raises(ValueError, match=r"-5\.0 mA is not a finite number >= 0"):
        g.set_current_limit_ma(-5.0)
    assert inner.current_limits == []


def test_hand_passes_everything_else_through():
    g, inner, _ = guarded_hand()
    g.connect()
    assert inner.connected and g.fingers == ("left", "right")
    g.command({"left": 0.1})
    g.flush()
    assert inner.commands == [(0.0, {"left": 0.1, "right": 0.0})]
    assert g.state().closure("left") == 0.0
    assert g.commands is inner.commands  # attribute access falls through to the driver
    g.close()
    assert not inner.connected


def guarded_arm(limits: Limits = LIMITS) -> tuple[GuardedArm, MockArm]:
    inner = MockArm(ManualClock(), home=Pose(0.0, 0.0, 100.0))
    return GuardedArm(inner, limits), inner


def test_arm_speed_clamp():
    g, inner = guarded_arm()
    g.move_to(Pose(10.0, 0.0, 100.0), 500.0)
    g.move_to(Pose(20.0, 0.0, 100.0), 150.0, accel_mm_s2=800.0)
    assert [(p, s) for _, p, s in inner.moves] == [(Pose(10.0, 0.0, 100.0), 200.0), (Pose(20.0, 0.0, 100.0), 150.0)]
    assert inner.motion.accel_mm_s2 == 800.0
    assert g.clamps == {"max_arm_speed_mm_s": 1}


def test_arm_workspace_clamp_per_axis():
    g, inner = guarded_arm()
    m = g.move_to(Pose(500.0, -80.0, 5.0, 30.0), 100.0)
    assert inner.moves[-1][1] == Pose(300.0, -50.0, 10.0, 30.0)  # rotation is not limited
    assert g.clamps == {"workspace": 3}
    assert m is inner.motion
    g.move_to(Pose(0.0, 0.0, 100.0), 100.0)
    assert g.clamps == {"workspace": 3}


@pytest.mark.parametrize(("pose", "speed", "message"), [
    (Pose(0.0, 0.0, 100.0), 0.0, "arm move refused: speed 0.0 mm/s is not a finite number > 0"),
    (Pose(0.0, 0.0, 100.0), -50.0, "arm move refused: speed -50.0 mm/s is not a finite number > 0"),
    (Pose(0.0, 0.0, 100.0), math.nan, "arm move refused: speed nan mm/s is not a finite number > 0"),
    (Pose(math.nan, 0.0, 100.0), 50.0, "arm move refused: target Pose(x_mm=nan, y_mm=0.0, z_mm=100.0, "
                                       "r_deg=0.0) is not finite"),
    (Pose(0.0, 0.0, 100.0, math.inf), 50.0, "arm move refused: target Pose(x_mm=0.0, y_mm=0.0, z_mm=100.0, "
                                            "r_deg=inf) is not finite"),
])
def test_bad_arm_moves_are_refused(pose, speed, message):
    g, inner = guarded_arm()
    with pytest.raises(ValueError) as e:
        g.move_to(pose, speed)
    assert str(e.value) == message
    assert inner.moves == []


def test_arm_passes_everything_else_through():
    g, inner = guarded_arm()
    g.connect()
    assert inner.connected
    g.move_to(Pose(10.0, 0.0, 100.0), 100.0)
    g.stop()
    assert inner.stops == 1 and inner.stopped
    assert g.pose() == inner.pose() and g.state().pose == inner.pose()
    assert g.stopped  # falls through
    g.close()
    assert not inner.connected


def _values(rng: np.random.Generator, n: int) -> list[float]:
    pool = [math.nan, math.inf, -math.inf, 0.0, 1.0, LIMITS.max_closure, LIMITS.min_closure, 1e9, -1e9]
    return [float(rng.choice(pool)) if rng.random() < 0.15 else float(rng.uniform(-0.5, 1.5)) for _ in range(n)]


def _clip(v: float) -> float:
    return min(LIMITS.max_closure, max(LIMITS.min_closure, v))


@pytest.mark.parametrize("seed", range(12))
def test_property_no_hand_command_reaching_the_driver_exceeds_the_limits(seed):
    """Random commands (out of range, NaN, several per cycle, resets by hold): whatever reaches the
    driver is in [min_closure, max_closure] and within max_closure_speed_per_s of the last value
    sent at an earlier time (or of the measured closure after a reset, taken into the range)."""
    rng = np.random.default_rng(seed)
    g, inner, clock = guarded_hand()
    lim = LIMITS
    history: dict[str, list[tuple[float, float]]] = {"left": [], "right": []}
    reset_state: tuple[float, dict[str, float]] | None = None
    checked = 0
    for _ in range(400):
        dt = float(rng.choice([0.0, 0.0, 1e-4, 1e-3, 1 / 30, 0.2]))
        clock.advance(dt)
        inner.step(dt)
        if rng.random() < 0.04:
            (g.hold if rng.random() < 0.5 else g.open)()
            g.flush()
            history = {"left": [], "right": []}
            reset_state = None
            continue
        fingers = [f for f in ("left", "right") if rng.random() < 0.8] or ["left"]
        cmd = dict(zip(fingers, _values(rng, len(fingers)), strict=True))
        n_received, n_states = len(inner.received), len(inner.states)
        if all(math.isfinite(v) for v in cmd.values()):
            g.command(cmd)
        else:
            with pytest.raises(ValueError):
                g.command(cmd)
        if len(inner.states) > n_states:  # the guard measured a fresh reference
            assert reset_state is None
            reset_state = inner.states[-1]
        if len(inner.received) == n_received:
            assert not all(math.isfinite(v) for v in cmd.values())  # only refused commands are dropped
            continue
        t, sent = inner.received[-1]
        assert set(sent) == set(cmd)
        assert reset_state is not None
        for f, v in sent.items():
            assert lim.min_closure <= v <= lim.max_closure, (f, v)
            earlier = [(tf, vf) for tf, vf in history[f] if tf < t]
            t_ref, ref = earlier[-1] if earlier else (reset_state[0], _clip(reset_state[1][f]))
            allowed = lim.max_closure_speed_per_s * max(t - t_ref, 1e-3)
            assert abs(v - ref) <= allowed + 1e-9, (f, v, ref, allowed)
            history[f].append((t, v))
            checked += 1
        g.flush()
    assert checked > 300
    assert g.clamps["max_closure_speed_per_s"] > 0 and g.clamps["max_closure"] > 0 and g.clamps["min_closure"] > 0


@pytest.mark.parametrize("seed", range(6))
def test_property_no_arm_move_reaching_the_driver_exceeds_the_limits(seed):
    rng = np.random.default_rng(100 + seed)
    g, inner = guarded_arm()
    lim = LIMITS
    for _ in range(300):
        xyz = rng.uniform(-1000.0, 1000.0, 3)
        if rng.random() < 0.1:
            xyz[rng.integers(3)] = rng.choice([math.nan, math.inf, -math.inf])
        speed = float(rng.choice([rng.uniform(-100.0, 1000.0), lim.max_arm_speed_mm_s, math.nan, 0.0],
                                 p=[0.85, 0.05, 0.05, 0.05]))
        pose = Pose(*map(float, xyz), float(rng.uniform(-180, 180)))
        n = len(inner.moves)
        if not (math.isfinite(speed) and speed > 0 and all(math.isfinite(v) for v in xyz)):
            with pytest.raises(ValueError):
                g.move_to(pose, speed)
            assert len(inner.moves) == n
            continue
        g.move_to(pose, speed)
        _, sent, sent_speed = inner.moves[-1]
        assert 0.0 < sent_speed <= lim.max_arm_speed_mm_s
        for v, lo, hi in zip(sent.as_tuple()[:3], lim.workspace_min_mm, lim.workspace_max_mm, strict=True):
            assert lo <= v <= hi
        assert sent.r_deg == pose.r_deg
    assert sum(g.clamps.values()) > 0


class CappedHand(RecordingHand):
    """A mock hand with a current ceiling of its own (like the sim and Dynamixel hands): it starts
    at the lower of its own current and the cap."""

    def __init__(self, clock: ManualClock):
        super().__init__(clock)
        self.calls: list[str] = []

    def cap_current_ma(self, current_ma: float) -> None:
        self.calls.append(f"cap {current_ma:g}")
        self.current_limit_ma = min(self.current_limit_ma, current_ma)

    def connect(self) -> None:
        self.calls.append("connect")
        super().connect()


def test_connect_caps_a_capped_hand_before_it_connects():
    clock = ManualClock()
    inner = CappedHand(clock)
    assert isinstance(inner, CurrentCap) and not isinstance(RecordingHand(clock), CurrentCap)
    g = GuardedHand(inner, Limits(max_current_ma=350.0), clock)
    g.connect()
    assert inner.calls == ["cap 350", "connect"]
    assert inner.current_limit_ma == 350.0 and inner.current_limits == []
    g2 = GuardedHand(CappedHand(clock), Limits(max_current_ma=900.0), clock)
    g2.connect()
    assert g2.inner.current_limit_ma == 600.0, "a cap above the hand's own current keeps its own"


def test_connect_sets_a_hand_without_a_ceiling_to_the_limit():
    g, inner, _ = guarded_hand()
    g.connect()
    assert [c for _, c in inner.current_limits] == [400.0] and inner.connected
    assert g.clamps == {}


def test_open_stops_at_min_closure_and_counts_it():
    g, inner, _ = guarded_hand()
    g.open()
    assert inner.received == [(0.0, {"left": 0.1, "right": 0.1})] and g.clamps == {"min_closure": 1}
    g2, inner2, _ = guarded_hand(Limits(min_closure=0.0))
    g2.open()
    assert inner2.mode == "open" and inner2.received == [] and g2.clamps == {}
