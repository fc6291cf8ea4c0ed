"""drivers.guard's grip force limit: from the hand's force estimate, no behaviour's command closes a
finger past `limits.max_grip_force_n`, and one above it is opened by a step."""

from __future__ import annotations

import numpy as np
import pytest

from drivers.guard import GRIP_RELIEF_STEP, GRIP_SLOW_FROM, GRIP_SLOW_STEP, GuardedHand
from drivers.mock import ManualClock, MockHand
from tests.drivers.recording_hand import RecordingHand
from vfgrasp_bt.core.limits import Limits


class SpringForce:
    """A force estimate like a pad sensor on a blocked finger: k per unit commanded closure past
    `block_at` (the force follows the command the hand was last sent), plus a scripted offset."""

    def __init__(self, hand: MockHand, k: float = 25.0, block_at: float = 0.3):
        self.hand, self.k, self.block_at = hand, k, block_at
        self.offset = dict.fromkeys(hand.fingers, 0.0)
        self.reads = 0

    def read(self) -> dict[str, float]:
        self.reads += 1
        return {f: max(0.0, self.k * (self.hand.target[f] - self.block_at)) + self.offset[f] for f in self.hand.fingers}


def grip_guarded(limit_n: float = 2.0, k: float = 25.0, speed_per_s: float = 100.0
                 ) -> tuple[GuardedHand, RecordingHand, ManualClock, SpringForce]:
    clock = ManualClock()
    inner = RecordingHand(clock)
    force = SpringForce(inner, k)
    limits = Limits(max_grip_force_n=limit_n, max_closure_speed_per_s=speed_per_s)
    g = GuardedHand(inner, limits, clock, force)
    g.command({"left": 0.0, "right": 0.0})  # the rate limit's reference: later cycles step from here
    g.flush()
    return g, inner, clock, force


def _cycle(g: GuardedHand, clock: ManualClock, command: dict[str, float] | None, dt: float = 1 / 30) -> None:
    clock.advance(dt)
    if command is not None:
        g.command(command)
    g.flush()


def test_a_finger_at_the_grip_limit_closes_no_further_and_one_above_it_opens_by_a_step():
    g, inner, clock, force = grip_guarded(limit_n=2.0, k=16.0)
    force.block_at = 0.25
    _cycle(g, clock, {"left": 0.25, "right": 0.25}, dt=1.0)  # at the block: no force yet
    for _ in range(2):  # a squeeze asking 0.0625 closure per frame: 1 N a frame, under 0.8 of the limit
        _cycle(g, clock, {"left": inner.target["left"] + 0.0625, "right": inner.target["right"] + 0.0625})
    assert inner.target["left"] == 0.375 and force.read()["left"] == 2.0
    _cycle(g, clock, {"left": 0.9, "right": 0.9})  # reached: no further, whatever is asked
    assert inner.target == {"left": 0.375, "right": 0.375}
    force.offset["left"] = 0.5  # the item presses harder (it swells, the arm pushes it): 2.5 N
    _cycle(g, clock, {"left": 0.9, "right": 0.9})
    assert inner.target == pytest.approx({"left": 0.375 - GRIP_RELIEF_STEP, "right": 0.375})
    assert g.clamps["max_grip_force_n"] == 4


def test_the_guard_opens_a_finger_above_the_limit_when_no_behaviour_commands_it():
    g, inner, clock, force = grip_guarded(limit_n=2.0)
    _cycle(g, clock, {"left": 0.35, "right": 0.35})
    force.offset["right"] = 3.0  # well above the limit with nothing commanding the hand
    opened = []
    for _ in range(5):
        _cycle(g, clock, None)
        opened.append(inner.target["right"])
    assert opened == pytest.approx([0.35 - GRIP_RELIEF_STEP * (i + 1) for i in range(5)])
    assert inner.target["left"] == pytest.approx(0.35)  # the finger under the limit is left alone


def test_hold_open_and_relax_are_not_undone_by_the_grip_limit():
    g, inner, clock, force = grip_guarded(limit_n=1.0)
    _cycle(g, clock, {"left": 0.3, "right": 0.3})
    force.offset = {"left": 3.0, "right": 3.0}  # still pressed while the fingers open
    g.open()
    _cycle(g, clock, None)
    assert inner.target == {"left": 0.0, "right": 0.0}
    clock.advance(1 / 30)
    g.hold()
    g.flush()
    assert inner.mode == "hold" and inner.resets == [clock.now()] and inner.received[-1][0] < clock.now()


def test_without_a_force_source_the_grip_limit_reads_nothing_and_changes_nothing():
    clock = ManualClock()
    inner = RecordingHand(clock)
    g = GuardedHand(inner, Limits(max_grip_force_n=0.1), clock)
    g.command({"left": 0.0, "right": 0.0})
    _cycle(g, clock, {"left": 0.9, "right": 0.9}, dt=1.0)
    assert inner.target == {"left": 0.9, "right": 0.9} and "max_grip_force_n" not in g.clamps


def test_the_force_is_read_once_per_cycle_however_many_commands():
    g, _, clock, force = grip_guarded()
    force.reads = 0
    for _ in range(3):
        clock.advance(1 / 30)
        for _ in range(4):
            g.command({"left": 0.2})
        g.flush()
    assert force.reads == 3


def test_near_the_limit_a_finger_closes_in_small_steps_only():
    g, inner, clock, force = grip_guarded(limit_n=2.0, k=16.0)
    force.block_at = 0.25
    _cycle(g, clock, {"left": 0.25, "right": 0.25}, dt=1.0)
    force.offset["left"] = 1.7  # 0.85 of the limit
    _cycle(g, clock, {"left": 0.45, "right": 0.45})  # a tightening of 0.2 closure asked at once
    assert inner.target == pytest.approx({"left": 0.25 + GRIP_SLOW_STEP, "right": 0.45})


@pytest.mark.parametrize("seed", range(10))
def test_property_no_behaviour_pushes_a_finger_past_the_grip_limit(seed):
    """Random commands (jumps, several a cycle, cycles without one), random limits, plant gains,
    rate limits and disturbances, against the closure of the cycle before: a finger whose force read
    at least 0.8 of the limit closes by GRIP_SLOW_STEP at most, at the limit not at all, and above it
    is opened by a relief step (or what the rate limit allows of one)."""
    rng = np.random.default_rng(700 + seed)
    limit = float(rng.uniform(0.5, 6.0))
    k = float(rng.uniform(5.0, 60.0))
    g, inner, clock, force = grip_guarded(limit, k, speed_per_s=float(rng.choice([1.0, 2.0, 100.0])))
    dt = 1 / 30
    rate_step = g.limits.max_closure_speed_per_s * dt
    sent_before = dict(inner.target)
    for _ in range(300):
        clock.advance(dt)
        for f in inner.fingers:
            force.offset[f] = float(rng.choice([0.0, 0.0, 0.0, rng.uniform(0.0, 2.0 * limit)]))
        read = force.read()
        for _ in range(int(rng.integers(0, 4))):
            fingers = [f for f in inner.fingers if rng.random() < 0.7] or ["left"]
            g.command({f: float(rng.uniform(0.0, 1.0)) for f in fingers})
        g.flush()
        for f in inner.fingers:
            now_sent = inner.target[f]
            if read[f] >= GRIP_SLOW_FROM * limit:
                assert now_sent <= sent_before[f] + GRIP_SLOW_STEP + 1e-9, (f, read[f], now_sent, sent_before[f])
            if read[f] >= limit:
                assert now_sent <= sent_before[f] + 1e-9, (f, read[f], now_sent, sent_before[f])
            if read[f] > limit:
                opened = sent_before[f] - min(GRIP_RELIEF_STEP, rate_step)
                assert now_sent <= max(g.limits.min_closure, opened) + 1e-9, (f, read[f], now_sent, sent_before[f])
        sent_before = dict(inner.target)
    assert g.clamps["max_grip_force_n"] > 0
