"""Every driver class in the repository satisfies its device Protocol structurally: isinstance
checks on instances built without hardware, plus member-by-member signature checks (which also
cover classes whose properties need a started device)."""

from __future__ import annotations

import inspect
import typing
from collections.abc import Iterator

import pytest

from drivers import protocols as P
from drivers.cell import load_cell_config
from drivers.dynamixel_hand import DynamixelHand, DynamixelHandSettings, FingerCalibration
from drivers.force import CurrentForceEstimator, MockTactileLink, TactileGripSensor, default_regions
from drivers.guard import GuardedArm, GuardedHand
from drivers.hardware import MonotonicClock, OperatorFeeder
from drivers.mg400 import MG400Arm, MG400Motion, MG400Settings
from drivers.mock import MockArm, MockCamera, MockFeeder, MockForce, MockHand, MockMotion, make_rig
from drivers.realsense import PlaybackCamera, PlaybackSettings, RealSenseCamera, RealSenseSettings
from drivers.replay import (
    ReplayArm,
    ReplayCamera,
    ReplayClock,
    ReplayDevices,
    ReplayFeeder,
    ReplayForce,
    ReplayHand,
    ReplayMotion,
    Tick,
)
from drivers.sim import devices as sim
from vfgrasp_bt.core.calibration import CurrentCalibration
from vfgrasp_bt.core.errors import DeviceError
from vfgrasp_bt.core.limits import Limits
from vfgrasp_bt.core.types import Pose

PROTOCOLS = (P.Clock, P.Camera, P.Hand, P.Motion, P.Arm, P.ForceSensor, P.Feeder)

# every concrete driver class and the protocol it implements
DRIVERS: list[tuple[type, type]] = [
    (MockCamera, P.Camera), (MockHand, P.Hand), (MockArm, P.Arm), (MockMotion, P.Motion),
    (MockForce, P.ForceSensor), (MockFeeder, P.Feeder),
    (sim.SimClock, P.Clock), (sim.SimCamera, P.Camera), (sim.SimHand, P.Hand), (sim.SimArm, P.Arm),
    (sim.SimMotion, P.Motion), (sim.SimForce, P.ForceSensor), (sim.SimFeeder, P.Feeder),
    (ReplayClock, P.Clock), (ReplayCamera, P.Camera), (ReplayHand, P.Hand), (ReplayArm, P.Arm),
    (ReplayMotion, P.Motion), (ReplayForce, P.ForceSensor), (ReplayFeeder, P.Feeder),
    (PlaybackCamera, P.Camera), (RealSenseCamera, P.Camera),
    (DynamixelHand, P.Hand), (MG400Arm, P.Arm), (MG400Motion, P.Motion),
    (CurrentForceEstimator, P.ForceSensor), (TactileGripSensor, P.ForceSensor),
    (GuardedHand, P.Hand), (GuardedArm, P.Arm), (MonotonicClock, P.Clock), (OperatorFeeder, P.Feeder),
]


def members(proto: type) -> list[str]:
    return sorted(typing._get_protocol_attrs(proto))  # type: ignore[attr-defined]


def params(fn: typing.Any) -> list[inspect.Parameter]:
    return [p for p in inspect.signature(fn).parameters.values() if p.name != "self"]


def check_structure(cls: type, proto: type) -> list[str]:
    """What `cls` lacks or gets wrong for `proto`, read from the class (no instance needed)."""
    wrong = []
    hints = typing.get_type_hints(proto)
    for name in members(proto):
        want = inspect.getattr_static(proto, name, None)
        have = inspect.getattr_static(cls, name, None)
        if name in hints and not callable(want):  # a data member (Hand.fingers)
            if have is None and name not in typing.get_type_hints(cls) and name not in _init_assigns(cls):
                wrong.append(f"{name}: missing attribute")
            continue
        if isinstance(want, property):
            if have is None and name not in _init_assigns(cls):
                wrong.append(f"{name}: missing property")
            elif have is not None and callable(have) and not isinstance(have, property):
                wrong.append(f"{name}: a method, not a property")
            continue
        if have is None or not callable(have):
            wrong.append(f"{name}: missing method")
            continue
        want_ps, have_ps = params(want), params(have)
        if [p.name for p in have_ps[:len(want_ps)]] != [p.name for p in want_ps]:
            wrong.append(f"{name}: parameters {[p.name for p in have_ps]} do not match "
                         f"{[p.name for p in want_ps]}")
            continue
        for w, h in zip(want_ps, have_ps, strict=False):
            if w.default is not inspect.Parameter.empty and h.default is inspect.Parameter.empty:
                wrong.append(f"{name}: '{h.name}' must be optional")
        for extra in have_ps[len(want_ps):]:
            if extra.default is inspect.Parameter.empty and extra.kind not in (
                    inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD):
                wrong.append(f"{name}: extra required parameter '{extra.name}'")
    return wrong


def _init_assigns(cls: type) -> set[str]:
    """Attribute names `__init__` (or a dataclass field) sets on the instance."""
    names = set(getattr(cls, "__dataclass_fields__", {}))
    try:
        src = inspect.getsource(cls.__init__)
    except (OSError, TypeError):
        return names
    return names | {part.split("=")[0].strip().removeprefix("self.").split(":")[0]
                    for part in src.splitlines() if part.strip().startswith("self.") and "=" in part}


@pytest.mark.parametrize("cls, proto", DRIVERS, ids=[f"{c.__name__}-{p.__name__}" for c, p in DRIVERS])
def test_every_driver_class_has_the_protocol_members(cls, proto):
    assert check_structure(cls, proto) == []


def test_the_structure_check_can_fail():
    class Half:
        def now(self, offset_s: float) -> float:
            return offset_s

        def start(self) -> None: ...

        def read(self) -> None: ...

        def intrinsics(self) -> None: ...

    assert check_structure(Half, P.Clock) == ["now: extra required parameter 'offset_s'"]
    assert check_structure(Half, P.Camera) == [
        "intrinsics: a method, not a property", "read: parameters [] do not match ['timeout_s']",
        "stop: missing method"]
    assert not isinstance(Half(), P.Camera)


def test_every_protocol_is_runtime_checkable_and_has_a_driver():
    for proto in PROTOCOLS:
        assert getattr(proto, "_is_runtime_protocol", False), proto.__name__
        assert any(p is proto for _, p in DRIVERS), proto.__name__


def test_mock_drivers_are_instances():
    rig = make_rig()
    pairs = [(rig.clock, P.Clock), (rig.camera, P.Camera), (rig.hand, P.Hand), (rig.arm, P.Arm),
             (rig.force, P.ForceSensor), (rig.feeder, P.Feeder),
             (rig.arm.move_to(Pose(250.0, 0.0, 110.0, 0.0), 50.0), P.Motion)]
    for obj, proto in pairs:
        assert isinstance(obj, proto), type(obj).__name__


@pytest.fixture(scope="module")
def sim_cell() -> Iterator[typing.Any]:
    from drivers.sim.cell import make_sim_cell

    cell = make_sim_cell(load_cell_config("sim"), object="tofu", seed=0)
    yield cell
    cell.close()


def test_sim_drivers_are_instances(sim_cell):
    c = sim_cell
    for obj, proto in [(c.clock, P.Clock), (c.camera, P.Camera), (c.hand, P.Hand), (c.arm, P.Arm),
                       (c.force, P.ForceSensor), (c.feeder, P.Feeder)]:
        assert isinstance(obj, proto), type(obj).__name__
    motion = c.arm.move_to(c.arm.pose(), 50.0)
    assert isinstance(motion, P.Motion)
    motion.cancel()


def test_replay_drivers_are_instances():
    frame = make_rig().camera.blank(0, 0.0)
    dev = ReplayDevices([Tick(0.0, frame=frame, force={"left": 0.0, "right": 0.0})])
    arm = ReplayArm(dev)
    for obj, proto in [(dev.clock, P.Clock), (ReplayCamera(dev), P.Camera), (ReplayHand(dev), P.Hand),
                       (arm, P.Arm), (ReplayForce(dev), P.ForceSensor), (ReplayFeeder(), P.Feeder),
                       (ReplayMotion(Pose(0.0, 0.0, 0.0, 0.0), arm), P.Motion)]:
        assert isinstance(obj, proto), type(obj).__name__


def test_hardware_drivers_built_without_hardware_are_instances():
    fingers = {"left": FingerCalibration(1, 205, 3071), "right": FingerCalibration(2, 205, 3071)}
    hand = DynamixelHand(DynamixelHandSettings(port="/dev/null-no-such-bus", fingers=fingers))
    arm = MG400Arm(MG400Settings(host="127.0.0.1"))
    rig = make_rig()
    cal = {f: CurrentCalibration(gain_n_per_ma=0.01, offset_ma=30.0) for f in ("left", "right")}
    regions = default_regions()
    tactile = TactileGripSensor(MockTactileLink(lambda: {"left": 0.0, "right": 0.0}, regions), regions,
                                {"left": 0.01, "right": 0.01})
    for obj, proto in [(hand, P.Hand), (arm, P.Arm), (MonotonicClock(), P.Clock), (OperatorFeeder(), P.Feeder),
                       (GuardedHand(rig.hand, Limits(), rig.clock), P.Hand), (GuardedArm(rig.arm, Limits()), P.Arm),
                       (CurrentForceEstimator(rig.hand, cal), P.ForceSensor), (tactile, P.ForceSensor)]:
        assert isinstance(obj, proto), type(obj).__name__


@pytest.mark.parametrize("camera", [PlaybackCamera(PlaybackSettings(path="missing.db3")),
                                    RealSenseCamera(RealSenseSettings())], ids=["playback", "realsense"])
def test_realsense_cameras_are_checked_by_structure_before_start(camera):
    """Their `intrinsics` raises until start() (it needs the device or recording), and isinstance
    on Python 3.11 evaluates properties, so these classes are checked member by member instead."""
    with pytest.raises(DeviceError, match=r"intrinsics are known once start\(\) has run$"):
        _ = camera.intrinsics
    assert check_structure(type(camera), P.Camera) == []
    assert all(callable(getattr(camera, m)) for m in ("start", "read", "stop"))
