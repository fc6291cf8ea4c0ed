"""`sense`: reads the camera (which moves the mock cell's clock) and the device states."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from behaviours.sense import Sense
from drivers.mock import cell_from_rig, make_rig
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import DeviceFault, DeviceTimeout, ParameterError
from vfgrasp_bt.core.types import ArmState, Frame, HandState, PerFinger


def bb(key: str):
    return py_trees.blackboard.Blackboard.get(key)


def setup_sense(**params):
    rig = make_rig(width=32, height=24)
    cell = cell_from_rig(rig).for_behaviours()
    cell.connect()
    sense = Sense(name="sense", **params)
    sense.setup(cell=cell)
    return rig, cell, sense


def test_writes_frame_states_force_and_clock():
    rig, _, sense = setup_sense()
    sense.tick_once()
    assert sense.status == Status.SUCCESS
    frame = bb(K.CAMERA_FRAME)
    assert isinstance(frame, Frame) and frame.index == 0
    assert isinstance(bb(K.HAND_STATE), HandState) and isinstance(bb(K.ARM_STATE), ArmState)
    assert bb(K.FORCE_N) == PerFinger(left=0.0, right=0.0) and isinstance(bb(K.FORCE_N), PerFinger)
    assert bb(K.CLOCK_S) == pytest.approx(1 / 30) == rig.clock.now()
    assert bb(K.HAND_STATE).timestamp_s == rig.clock.now()
    sense.tick_once()
    assert bb(K.CAMERA_FRAME).index == 1 and bb(K.CLOCK_S) == pytest.approx(2 / 30)


def test_states_are_read_after_the_frame_moved_the_devices():
    rig, _, sense = setup_sense()
    rig.hand.command({"left": 1.0, "right": 1.0})
    rig.hand.flush()
    sense.tick_once()
    assert bb(K.HAND_STATE).closure("left") == rig.hand.closure["left"] > 0.0


def test_no_force_sensor_writes_none():
    rig = make_rig(width=32, height=24)
    cell = cell_from_rig(rig)
    cell.force = None
    cell.connect()
    sense = Sense()
    sense.setup(cell=cell)
    sense.tick_once()
    assert sense.status == Status.SUCCESS and bb(K.FORCE_N) is None


def test_passes_the_frame_timeout_and_device_errors_propagate():
    rig, _, sense = setup_sense(frame_timeout_s=0.25)
    rig.camera.timeout_at_s = 0.0
    with pytest.raises(DeviceTimeout) as e:
        sense.tick_once()
    assert str(e.value) == "camera: no frame within 0.25 s"
    assert rig.clock.now() == pytest.approx(0.25)


def test_hand_fault_propagates():
    from drivers.mock import Fault

    rig, _, sense = setup_sense()
    rig.hand.fault = Fault(0.0, DeviceFault("hand", "overload"))
    with pytest.raises(DeviceFault, match="hand: overload"):
        sense.tick_once()


def test_declarations_and_parameter_range():
    assert Sense.tag == "sense"
    assert set(Sense.writes) == {K.CAMERA_FRAME, K.HAND_STATE, K.ARM_STATE, K.FORCE_N, K.CLOCK_S}
    assert Sense().p.frame_timeout_s == 1.0
    assert Sense(frame_timeout_s="200 ms").p.frame_timeout_s == pytest.approx(0.2)
    with pytest.raises(ParameterError) as e:
        Sense(frame_timeout_s=60)
    assert str(e.value) == "frame_timeout_s: 60 s is above the maximum 30 s"


def test_without_setup():
    with pytest.raises(RuntimeError, match=r"sense: setup\(cell=...\) was not called"):
        Sense().tick_once()
