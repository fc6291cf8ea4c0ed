"""`release`: commands the fingers open, succeeds once the sensed closure arrives, times out."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from behaviours.release import Release
from drivers.mock import MockRig, cell_from_rig, make_rig
from tests.behaviours.rooted import behind_sense, set_up_alone
from vfgrasp_bt.core.errors import ParameterError


def rooted(release: Release, closed_at: float = 0.6) -> tuple[MockRig, py_trees.composites.Sequence]:
    rig = make_rig(width=32, height=24)
    rig.hand.closure = {"left": closed_at, "right": closed_at}
    rig.hand.target = dict(rig.hand.closure)
    cell = cell_from_rig(rig).for_behaviours()
    cell.connect()
    root = behind_sense(cell, release, start_camera=False)
    return rig, root


def tick(rig: MockRig, root: py_trees.behaviour.Behaviour) -> Status:
    root.tick_once()
    rig.hand.flush()  # the runner's act step
    return root.status


def test_opens_and_succeeds_once_open():
    release = Release(name="drop")
    rig, root = rooted(release)
    assert tick(rig, root) == Status.RUNNING
    assert rig.hand.commands == [(pytest.approx(1 / 30), {"left": 0.0, "right": 0.0})]
    (event,) = release.take_events()
    assert (event.kind, event.message, event.snapshot, event.stage) == ("release", "opening the fingers", True,
                                                                        "drop")
    n = 1
    while tick(rig, root) == Status.RUNNING:
        n += 1
        assert n < 100
    assert release.status == Status.SUCCESS
    assert all(c <= 0.03 for c in rig.hand.closure.values())
    assert 17 <= n <= 22  # 0.6 at 1/s, the last 0.03 inside the tolerance
    assert all(cmd == {"left": 0.0, "right": 0.0} for _, cmd in rig.hand.commands)
    assert len(rig.hand.commands) == n + 1  # kept commanding every tick


def test_partial_open_with_tolerance():
    release = Release(closure=0.3, tolerance=0.05)
    rig, root = rooted(release)
    while tick(rig, root) == Status.RUNNING:
        pass
    assert release.status == Status.SUCCESS
    assert rig.hand.closure["left"] == pytest.approx(0.3, abs=0.05)
    assert rig.hand.commands[-1][1] == {"left": 0.3, "right": 0.3}


def test_already_open_succeeds_on_the_first_tick():
    release = Release()
    rig, root = rooted(release, closed_at=0.0)
    assert tick(rig, root) == Status.SUCCESS


def test_timeout_when_the_fingers_do_not_move():
    release = Release(timeout_s=0.5)
    rig, root = rooted(release)
    rig.hand.relax()  # torque off: the fingers stay where they are
    statuses = []
    while not statuses or statuses[-1] == Status.RUNNING:
        statuses.append(tick(rig, root))
        assert len(statuses) < 40
    assert statuses[-1] == Status.FAILURE and 16 <= len(statuses) <= 17
    assert release.feedback_message == "fingers not open within 0.5 s"
    kinds = [e.kind for e in release.take_events()]
    assert kinds == ["release", "failure"]


def test_interrupt_leaves_the_hand_to_the_safe_state():
    release = Release()
    rig, root = rooted(release)
    tick(rig, root)
    tick(rig, root)
    root.stop(Status.INVALID)
    assert release.status == Status.INVALID and root.status == Status.INVALID
    n = len(rig.hand.commands)
    rig.hand.flush()
    assert len(rig.hand.commands) == n  # nothing new queued by the interrupt


def test_without_a_hand_state_it_waits_then_times_out():
    release = Release(timeout_s=0.2)
    rig = set_up_alone(release)
    release.tick_once()
    assert release.status == Status.RUNNING
    rig.clock.advance(0.3)
    release.tick_once()
    assert release.status == Status.FAILURE and release.feedback_message == "fingers not open within 0.2 s"


def test_parameters():
    with pytest.raises(ParameterError) as e:
        Release(closure=1.5)
    assert str(e.value) == "closure: 1.5 is above the maximum 1"
    with pytest.raises(ParameterError) as e:
        Release(timeout_s="2 min")
    assert str(e.value) == "timeout_s: 120 s is above the maximum 60 s"
    p = Release(tolerance="5 %", timeout_s="1 min").p
    assert (p.closure, p.tolerance, p.timeout_s) == (0.0, pytest.approx(0.05), 60.0)


def test_after_a_low_approach_it_opens_no_further_than_the_pre_shape():
    import py_trees

    from vfgrasp_bt.core import keys as K
    from vfgrasp_bt.core.preshape import Preshape

    release = Release(name="drop")
    rig, root = rooted(release)
    py_trees.blackboard.Blackboard.set(K.GRASP_PRESHAPE, Preshape(low=True, closure=0.13, dz_mm=-4.0))
    while tick(rig, root) == Status.RUNNING:
        pass
    assert release.status == Status.SUCCESS
    assert rig.hand.commands[-1][1] == {"left": 0.13, "right": 0.13}
    assert rig.hand.closure["left"] == pytest.approx(0.13, abs=0.03)
