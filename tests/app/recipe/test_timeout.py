"""`timeout` on the cell clock: fires exactly at the duration, never on wall time, stops the
child, and never masks a result the child reached on the last tick."""

from __future__ import annotations

import time

import pytest
from py_trees import behaviours
from py_trees.behaviour import Behaviour
from py_trees.common import Status

from drivers.mock import ManualClock, cell_from_rig, make_rig
from vfgrasp_bt.app.recipe.timeout import ClockTimeout

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING


class Running(Behaviour):
    """RUNNING forever (or `then` after `ticks` ticks); records terminate calls."""

    def __init__(self, ticks: int | None = None, then: Status = S):
        super().__init__(name="child")
        self.limit, self.then = ticks, then
        self.ticks = 0
        self.stops: list[Status] = []

    def initialise(self) -> None:
        self.ticks = 0

    def update(self) -> Status:
        self.ticks += 1
        return self.then if self.limit is not None and self.ticks >= self.limit else R

    def terminate(self, new_status: Status) -> None:
        self.stops.append(new_status)


def make(duration_s: float, child: Behaviour | None = None) -> tuple[ClockTimeout, ManualClock]:
    clock = ManualClock(100.0)
    node = ClockTimeout("timeout", child or Running(), duration_s)
    node.setup(clock=clock)
    return node, clock


def test_fires_exactly_at_the_duration():
    node, clock = make(2.0)
    node.tick_once()
    assert node.status == R and node.feedback_message == "2 s left"
    clock.advance(1.999)
    node.tick_once()
    assert node.status == R and node.feedback_message == "0.001 s left"
    clock.advance(0.001)
    node.tick_once()
    assert node.status == F
    assert node.feedback_message == "timed out after 2 s"


def test_never_fires_on_wall_time(monkeypatch):
    node, _clock = make(0.5)
    node.tick_once()
    real = time.monotonic()
    monkeypatch.setattr(time, "monotonic", lambda: real + 3600.0)
    monkeypatch.setattr(time, "time", lambda: real + 3600.0)
    for _ in range(5):
        node.tick_once()
    assert node.status == R


def test_stops_the_child_when_it_fires():
    child = Running()
    node, clock = make(1.0, child)
    node.tick_once()
    clock.advance(1.0)
    node.tick_once()
    assert node.status == F
    assert child.status == Status.INVALID
    assert child.stops == [Status.INVALID]


def test_a_child_finishing_on_the_last_tick_keeps_its_result():
    child = Running(ticks=2, then=S)
    node, clock = make(1.0, child)
    node.tick_once()
    clock.advance(5.0)
    node.tick_once()
    assert node.status == S and child.status == S


def test_a_child_failure_passes_through_before_the_deadline():
    node, _ = make(1.0, behaviours.StatusQueue("c", queue=[R], eventually=F))
    node.tick_once()
    node.tick_once()
    assert node.status == F
    assert node.feedback_message != "timed out after 1 s"


def test_the_clock_restarts_with_each_run():
    node, clock = make(1.0, Running(ticks=2, then=S))
    node.tick_once()
    clock.advance(0.9)
    node.tick_once()
    assert node.status == S
    clock.advance(0.9)  # 1.8 s since the first start, 0 s into the second run
    node.tick_once()
    assert node.status == R
    clock.advance(0.99)
    node.tick_once()
    assert node.status == S


def test_zero_duration_fails_a_running_child_at_once():
    node, _ = make(0.0)
    node.tick_once()
    assert node.status == F


def test_takes_the_clock_from_the_cell():
    rig = make_rig()
    cell = cell_from_rig(rig)
    node = ClockTimeout("timeout", Running(), 0.25)
    node.setup(cell=cell)
    node.tick_once()
    rig.clock.advance(0.25)
    node.tick_once()
    assert node.status == F


def test_without_setup_it_says_what_is_missing():
    node = ClockTimeout("pick/timeout", Running(), 1.0)
    node.setup()
    with pytest.raises(RuntimeError, match=r"^pick/timeout: setup\(cell=\.\.\.\) was not called, so the "
                                           r"timeout has no clock$"):
        node.tick_once()
