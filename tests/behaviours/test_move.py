"""`move`: starts one arm move, waits for arrival, fails on errors and timeouts, cancels on interrupt."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from behaviours.move import Move
from drivers.mock import Fault, MockRig, cell_from_rig, make_rig
from tests.behaviours.rooted import behind_sense
from vfgrasp_bt.core.errors import DeviceFault, ParameterError
from vfgrasp_bt.core.types import Pose

HOME = Pose(250.0, 0.0, 120.0, 0.0)


def rooted(*stages: py_trees.behaviour.Behaviour) -> tuple[MockRig, py_trees.composites.Sequence]:
    """The runner's shape: a memory=False root with sense first, then the stage(s)."""
    rig = make_rig(width=32, height=24)
    cell = cell_from_rig(rig).for_behaviours()
    cell.connect()
    root = behind_sense(cell, *stages, start_camera=False)
    return rig, root


def tick(rig: MockRig, root: py_trees.behaviour.Behaviour, n: int = 1) -> Status:
    for _ in range(n):
        root.tick_once()
        rig.hand.flush()
    return root.status


def test_moves_and_succeeds_on_arrival():
    move = Move(name="up", to={"x_mm": 250, "y_mm": 0, "z_mm": 150}, speed_mm_s=30.0)
    rig, root = rooted(move)
    assert tick(rig, root) == Status.RUNNING
    assert move.status == Status.RUNNING and root.children[0].status == Status.SUCCESS
    assert rig.arm.moves == [(pytest.approx(1 / 30), Pose(250.0, 0.0, 150.0, 0.0), 30.0)]
    assert move.feedback_message == "moving to Pose(x_mm=250.0, y_mm=0.0, z_mm=150.0, r_deg=0.0)"
    assert rig.arm.motion.accel_mm_s2 is None  # 0 means the arm's default
    n = 1
    while tick(rig, root) == Status.RUNNING:
        n += 1
        assert n < 100
    assert move.status == Status.SUCCESS and root.status == Status.SUCCESS
    assert 29 <= n <= 32  # 30 mm at 30 mm/s, one frame per tick at 30 fps
    assert rig.arm.pose() == Pose(250.0, 0.0, 150.0, 0.0)
    assert len(rig.arm.moves) == 1  # one command for the whole move
    assert move.take_events() == []


def test_acceleration_is_passed():
    move = Move(to={"x_mm": 250, "y_mm": 0, "z_mm": 130}, accel_mm_s2="2 m/s^2")
    rig, root = rooted(move)
    tick(rig, root)
    assert rig.arm.motion.accel_mm_s2 == pytest.approx(2000.0)


def test_timeout_fails_and_cancels_the_motion():
    move = Move(name="slow", to={"x_mm": 250, "y_mm": 0, "z_mm": 400}, speed_mm_s=1.0, timeout_s=0.5)
    rig, root = rooted(move)
    statuses = []
    while not statuses or statuses[-1] == Status.RUNNING:
        statuses.append(tick(rig, root))
        assert len(statuses) < 40
    assert statuses[-1] == Status.FAILURE and move.status == Status.FAILURE
    assert 16 <= len(statuses) <= 17  # elapsed > 0.5 s on the injected clock, started at the first frame
    assert move.feedback_message == "arm did not arrive within 0.5 s"
    assert rig.arm.stopped  # the motion was cancelled
    z = rig.arm.pose().z_mm
    (event,) = [e for e in move.take_events() if e.kind == "failure"]
    assert event.message == "arm did not arrive within 0.5 s" and event.stage == "slow"
    rig.arm.step(1.0)
    assert rig.arm.pose().z_mm == z


def test_arm_error_fails_with_the_reason():
    move = Move(to={"x_mm": 250, "y_mm": 0, "z_mm": 200})
    rig, root = rooted(move)
    tick(rig, root)
    rig.arm.motion.error = "collision detected"
    assert tick(rig, root) == Status.FAILURE
    assert move.status == Status.FAILURE
    assert move.feedback_message == "arm move failed: collision detected"


def test_interrupt_cancels_the_running_move():
    move = Move(to={"x_mm": 250, "y_mm": 0, "z_mm": 200}, speed_mm_s=10.0)
    rig, root = rooted(move)
    tick(rig, root, 3)
    motion = rig.arm.motion
    root.stop(Status.INVALID)
    assert move.status == Status.INVALID and root.status == Status.INVALID
    assert motion.cancelled and rig.arm.stopped


def test_a_finished_move_is_not_cancelled_on_interrupt():
    move = Move(to={"x_mm": 250, "y_mm": 0, "z_mm": 121}, speed_mm_s=100.0)
    rig, root = rooted(move)
    tick(rig, root, 2)
    assert move.status == Status.SUCCESS
    done = rig.arm.moves[-1]
    root.stop(Status.INVALID)
    assert rig.arm.moves[-1] == done and rig.arm.stops == 0


def test_restart_after_success_moves_again():
    move = Move(to={"x_mm": 250, "y_mm": 0, "z_mm": 121}, speed_mm_s=100.0)
    rig, root = rooted(move)
    tick(rig, root, 2)
    assert move.status == Status.SUCCESS
    tick(rig, root)
    assert len(rig.arm.moves) == 2


def test_a_faulting_arm_raises_and_interrupting_afterwards_is_safe():
    move = Move(to={"x_mm": 250, "y_mm": 0, "z_mm": 200})
    rig, root = rooted(move)

    def failing_move(*_args: object, **_kwargs: object) -> None:
        raise DeviceFault("arm", "error mode")

    rig.arm.move_to = failing_move  # type: ignore[method-assign]
    with pytest.raises(DeviceFault, match="arm: error mode"):
        tick(rig, root)  # device errors propagate to the runner
    root.stop(Status.INVALID)  # used to raise AttributeError (no motion to cancel) in the safety path
    assert move.status == Status.INVALID and rig.arm.moves == []


def test_an_arm_fault_seen_by_sense_propagates():
    move = Move(to={"x_mm": 250, "y_mm": 0, "z_mm": 200})
    rig, root = rooted(move)
    rig.arm.fault = Fault(0.0, DeviceFault("arm", "error mode"))
    with pytest.raises(DeviceFault):
        tick(rig, root)
    assert rig.arm.moves == []


def test_parameters():
    with pytest.raises(ParameterError) as e:
        Move()
    assert str(e.value) == "to: missing required parameter 'to' for 'move'"
    with pytest.raises(ParameterError) as e:
        Move(to={"x_mm": 1, "y_mm": 2})
    assert str(e.value) == "to: pose is missing z_mm"
    with pytest.raises(ParameterError) as e:
        Move(to={"x_mm": 1, "y_mm": 2, "z_mm": 3}, speed_mm_s="2 m/s")
    assert str(e.value) == "speed_mm_s: 2000 mm/s is above the maximum 1000 mm/s"
    with pytest.raises(ParameterError) as e:
        Move(to={"x_mm": 1, "y_mm": 2, "z_mm": 3}, sped_mm_s=3)
    assert str(e.value) == "sped_mm_s: unknown parameter 'sped_mm_s' for 'move' (did you mean 'speed_mm_s'?)"
    assert Move(to={"x_mm": 1, "y_mm": 2, "z_mm": "3 cm"}).p.to == Pose(1.0, 2.0, 30.0)
