"""`wait`: succeeds after a duration on the injected cell clock."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from behaviours.wait import Wait
from drivers.mock import cell_from_rig, make_rig
from tests.behaviours.rooted import behind_sense, set_up_alone
from vfgrasp_bt.core.errors import ParameterError


def test_waits_on_the_cell_clock_without_the_camera():
    wait = Wait(name="settle", duration_s=0.5)
    rig = set_up_alone(wait)
    rig.clock.advance(10.0)
    wait.tick_once()
    assert wait.status == Status.RUNNING and wait.started_s == 10.0
    rig.clock.advance(0.49)
    wait.tick_once()
    assert wait.status == Status.RUNNING
    rig.clock.advance(0.01)
    wait.tick_once()
    assert wait.status == Status.SUCCESS
    assert wait.elapsed_s() == pytest.approx(0.5)


def test_in_a_sequence_with_sense_counts_frames():
    rig = make_rig(width=32, height=24, fps=10.0)
    cell = cell_from_rig(rig).for_behaviours()
    cell.connect()
    wait = Wait(duration_s="300 ms")
    root = behind_sense(cell, wait, start_camera=False)
    statuses = []
    for _ in range(6):
        root.tick_once()
        statuses.append(wait.status)
    # started at the first frame (0.1 s); done once 0.3 s have passed: the fourth frame (0.4 s)
    assert statuses[:4] == [Status.RUNNING] * 3 + [Status.SUCCESS]
    assert root.children[0].status == Status.SUCCESS


def test_zero_duration_succeeds_at_once():
    wait = Wait(duration_s=0)
    set_up_alone(wait)
    wait.tick_once()
    assert wait.status == Status.SUCCESS


def test_restarts_its_timer_and_interrupts_cleanly():
    wait = Wait(duration_s=1.0)
    rig = set_up_alone(wait)
    wait.tick_once()
    rig.clock.advance(0.7)
    wait.tick_once()
    wait.stop(Status.INVALID)
    assert wait.status == Status.INVALID
    rig.clock.advance(0.7)
    wait.tick_once()  # a new start: 0.7 s into a fresh 1 s wait
    assert wait.status == Status.RUNNING and wait.started_s == pytest.approx(1.4)
    rig.clock.advance(1.0)
    wait.tick_once()
    assert wait.status == Status.SUCCESS


def test_parameters():
    assert Wait().p.duration_s == 0.5
    with pytest.raises(ParameterError) as e:
        Wait(duration_s=-1)
    assert str(e.value) == "duration_s: -1 s is below the minimum 0 s"
    with pytest.raises(ParameterError) as e:
        Wait(duration_s="2 mm")
    assert str(e.value) == "duration_s: '2 mm' is a length, expected a time in s"
