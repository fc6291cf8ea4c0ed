"""Small deterministic fakes for unit tests and the mock cell (dm_control's fake_physics habit).

Time moves only when the camera is read (lockstep, like the simulated cell): each read advances
the `ManualClock` by one frame period and steps the hand and arm dynamics. Hand and arm record
every command; faults are scripted by time (`Fault`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from drivers.cell import Cell, TruthSource, parse_safe_state
from vfgrasp_bt.core.errors import CellConfigError, DeviceError, DeviceTimeout, Problem
from vfgrasp_bt.core.types import FINGERS, ArmMode, ArmState, FingerState, Frame, HandState, Intrinsics, Pose
from vfgrasp_bt.core.yamlsafe import check_keys, loc_of


class ManualClock:
    """A clock that moves only when told to."""

    def __init__(self, start_s: float = 0.0):
        self._t = start_s

    def now(self) -> float:
        return self._t

    def advance(self, dt_s: float) -> None:
        self._t += dt_s


@dataclass
class Fault:
    """Raise `error` from the device's sensing/command calls once the clock reaches `at_s`."""

    at_s: float
    error: DeviceError
    fired: bool = False

    def check(self, now_s: float) -> None:
        if now_s >= self.at_s:
            self.fired = True
            raise self.error


def d405_intrinsics(width: int = 424, height: int = 240) -> Intrinsics:
    """D405-like pinhole intrinsics (HFOV ~ 90 deg) scaled to the resolution (docs/hardware.md §4)."""
    fx = 426.6 * width / 848.0
    return Intrinsics(width, height, fx, fx, (width - 1) / 2.0, (height - 1) / 2.0)


FrameSource = Callable[[int, float], Frame]


class MockCamera:
    """Frames from a list, an iterator, or a callable `(index, t_s) -> Frame`; advances the clock.

    `timeout_at_s` scripts a frame timeout (DeviceTimeout) from that time on.
    """

    def __init__(self, clock: ManualClock, source: Iterable[Frame] | FrameSource | None = None,
                 fps: float = 30.0, width: int = 424, height: int = 240,
                 on_tick: Callable[[float], None] | None = None, timeout_at_s: float | None = None):
        self.clock = clock
        self.fps = fps
        self._intrinsics = d405_intrinsics(width, height)
        self._callable: FrameSource | None = None
        self._iter: Iterator[Frame] | None = None
        if callable(source):
            self._callable = source
        elif source is not None:
            self._iter = iter(source)
        self.on_tick = on_tick
        self.timeout_at_s = timeout_at_s
        self.index = 0
        self.running = False
        self.reads = 0

    @property
    def intrinsics(self) -> Intrinsics:
        return self._intrinsics

    def start(self) -> None:
        self.running = True

    def stop(self) -> None:
        self.running = False

    def blank(self, index: int, t_s: float) -> Frame:
        i = self._intrinsics
        color = np.full((i.height, i.width, 3), 90, np.uint8)
        depth = np.full((i.height, i.width), 2500, np.uint16)
        return Frame(color, depth, 1e-4, i, t_s, index)

    def read(self, timeout_s: float) -> Frame:
        if not self.running:
            raise DeviceError("camera", "read() before start()")
        dt = 1.0 / self.fps
        if self.timeout_at_s is not None and self.clock.now() + dt >= self.timeout_at_s:
            self.clock.advance(timeout_s)
            raise DeviceTimeout("camera", f"no frame within {timeout_s:g} s")
        self.clock.advance(dt)
        if self.on_tick is not None:
            self.on_tick(dt)
        t = self.clock.now()
        if self._callable is not None:
            frame = self._callable(self.index, t)
        elif self._iter is not None:
            try:
                frame = next(self._iter)
            except StopIteration:
                raise DeviceTimeout("camera", "the frame source is exhausted") from None
        else:
            frame = self.blank(self.index, t)
        self.index += 1
        self.reads += 1
        if frame.intrinsics != self._intrinsics:
            self._intrinsics = frame.intrinsics
        return frame


class MockHand:
    """Two fingers with first-order dynamics towards the commanded closure.

    A finger stops at `block_at[finger]` (an object in the way); pushing further raises the
    current by `stiffness_ma_per_closure` up to the current limit, like a current-limited servo.
    """

    fingers: tuple[str, ...] = FINGERS

    def __init__(self, clock: ManualClock, speed_per_s: float = 1.0, time_constant_s: float = 0.05,
                 stiffness_ma_per_closure: float = 2000.0, current_limit_ma: float = 600.0):
        self.clock = clock
        self.speed_per_s = speed_per_s
        self.time_constant_s = time_constant_s
        self.stiffness = stiffness_ma_per_closure
        self.current_limit_ma = current_limit_ma
        self.closure = dict.fromkeys(self.fingers, 0.0)
        self.target = dict.fromkeys(self.fingers, 0.0)
        self.pending: dict[str, float] | None = None
        self.block_at: dict[str, float | None] = dict.fromkeys(self.fingers)
        self.torque = True
        self.connected = False
        self.commands: list[tuple[float, dict[str, float]]] = []
        self.current_limits: list[tuple[float, float]] = []
        self.mode = "position"
        self.fault: Fault | None = None

    def connect(self) -> None:
        self.connected = True

    def close(self) -> None:
        self.connected = False

    def _check_fault(self) -> None:
        if self.fault is not None:
            self.fault.check(self.clock.now())

    def command(self, closure: Mapping[str, float]) -> None:
        self._check_fault()
        unknown = set(closure) - set(self.fingers)
        if unknown:
            raise ValueError(f"unknown finger(s) {sorted(unknown)}")
        self.pending = {**(self.pending or self.target), **{k: float(v) for k, v in closure.items()}}
        self.mode = "position"

    def flush(self) -> None:
        if self.pending is not None:
            self.target = self.pending
            self.commands.append((self.clock.now(), dict(self.pending)))
            self.pending = None

    def set_current_limit_ma(self, current_ma: float) -> None:
        self.current_limit_ma = float(current_ma)
        self.current_limits.append((self.clock.now(), float(current_ma)))

    def hold(self) -> None:
        self.torque = True
        self.pending = dict(self.closure)
        self.mode = "hold"

    def open(self) -> None:
        self.torque = True
        self.pending = dict.fromkeys(self.fingers, 0.0)
        self.mode = "open"

    def relax(self) -> None:
        self.torque = False
        self.mode = "relaxed"

    def step(self, dt_s: float) -> None:
        if not self.torque:
            return
        for f in self.fingers:
            err = self.target[f] - self.closure[f]
            rate = err / max(self.time_constant_s, dt_s)
            rate = max(-self.speed_per_s, min(self.speed_per_s, rate))
            new = self.closure[f] + rate * dt_s
            block = self.block_at[f]
            if block is not None and new > block:
                new = max(self.closure[f], block) if self.closure[f] <= block else self.closure[f]
            self.closure[f] = min(1.0, max(0.0, new))

    def current_ma(self, finger: str) -> float:
        block = self.block_at[finger]
        if not self.torque:
            return 0.0
        if block is None or self.target[finger] <= block:
            return 30.0
        return min(self.current_limit_ma, 30.0 + self.stiffness * (self.target[finger] - block))

    def state(self) -> HandState:
        self._check_fault()
        return HandState({f: FingerState(self.closure[f], self.current_ma(f),
                                         abs(self.target[f] - self.closure[f]) > 1e-3 and
                                         (self.block_at[f] is None or self.closure[f] < self.block_at[f]))
                          for f in self.fingers}, self.clock.now())


@dataclass
class MockMotion:
    arm: MockArm
    target: Pose
    speed_mm_s: float
    accel_mm_s2: float | None
    cancelled: bool = False
    finished: bool = False
    error: str | None = None

    def done(self) -> bool:
        return self.finished

    def cancel(self) -> None:
        if not self.finished:
            self.cancelled = True
            self.finished = True
            self.error = "cancelled"
            if self.arm.motion is self:
                self.arm.motion = None


class MockArm:
    """Moves in a straight line at the commanded speed; records every move."""

    def __init__(self, clock: ManualClock, home: Pose = Pose(250.0, 0.0, 120.0, 0.0)):
        self.clock = clock
        self._pose = home
        self.motion: MockMotion | None = None
        self.moves: list[tuple[float, Pose, float]] = []
        self.stops = 0
        self.connected = False
        self.fault: Fault | None = None
        self.error: str | None = None

    def connect(self) -> None:
        self.connected = True

    def close(self) -> None:
        self.connected = False

    def move_to(self, pose: Pose, speed_mm_s: float, accel_mm_s2: float | None = None) -> MockMotion:
        if self.fault is not None:
            self.fault.check(self.clock.now())
        if self.motion is not None:
            self.motion.cancel()
        self.motion = MockMotion(self, pose, float(speed_mm_s), accel_mm_s2)
        self.moves.append((self.clock.now(), pose, float(speed_mm_s)))
        return self.motion

    def pose(self) -> Pose:
        return self._pose

    def stop(self) -> None:
        self.stops += 1
        if self.motion is not None:
            self.motion.cancel()
        self.motion = None

    @property
    def stopped(self) -> bool:
        return self.motion is None

    def state(self) -> ArmState:
        if self.fault is not None:
            try:
                self.fault.check(self.clock.now())
            except DeviceError as e:
                self.error = str(e)
                raise
        mode = ArmMode.MOVING if self.motion is not None else ArmMode.IDLE
        return ArmState(self._pose, mode, self.error, self.clock.now())

    def step(self, dt_s: float) -> None:
        m = self.motion
        if m is None:
            return
        p, t = np.array(self._pose.as_tuple()), np.array(m.target.as_tuple())
        d = t - p
        dist = float(np.linalg.norm(d[:3]))
        step = m.speed_mm_s * dt_s
        if dist <= step and abs(d[3]) <= 90.0 * dt_s + 1e-9:
            self._pose = m.target
            m.finished = True
            self.motion = None
            return
        frac = min(1.0, step / dist) if dist > 0 else 1.0
        new = p + d * frac
        new[3] = p[3] + math.copysign(min(abs(d[3]), 90.0 * dt_s), d[3])
        self._pose = Pose(*map(float, new))


class MockForce:
    """Force per finger from a callable of the hand (default: a spring past the block point)."""

    def __init__(self, hand: MockHand, k_n_per_closure: float = 40.0):
        self.hand = hand
        self.k = k_n_per_closure

    def read(self) -> dict[str, float]:
        out = {}
        for f in self.hand.fingers:
            b = self.hand.block_at[f]
            out[f] = float(max(0.0, self.k * (self.hand.target[f] - b))) if b is not None else 0.0
        return out


class MockFeeder:
    """Records requests; `on_request` lets a test or scene make the object appear."""

    def __init__(self, on_request: Callable[[], None] | None = None,
                 on_remove: Callable[[], None] | None = None):
        self.requests = 0
        self.removals = 0
        self.present = False
        self.on_request = on_request
        self.on_remove = on_remove

    def request_object(self) -> None:
        self.requests += 1
        self.present = True
        if self.on_request:
            self.on_request()

    def remove_object(self) -> None:
        self.removals += 1
        self.present = False
        if self.on_remove:
            self.on_remove()


class MockTruth(TruthSource):
    def __init__(self, cell_devices: dict[str, Any]):
        self.devices = cell_devices

    def ground_truth(self) -> dict[str, Any]:
        hand: MockHand = self.devices["hand"]
        arm: MockArm = self.devices["arm"]
        return {"hand_closure": dict(hand.closure), "arm_pose": arm.pose().as_tuple(),
                "object_present": self.devices["feeder"].present}


@dataclass
class MockRig:
    """The pieces of a mock cell, for tests that want to script them directly."""

    clock: ManualClock
    camera: MockCamera
    hand: MockHand
    arm: MockArm
    force: MockForce
    feeder: MockFeeder
    extras: dict[str, Any] = field(default_factory=dict)

    def step(self, dt_s: float) -> None:
        self.hand.step(dt_s)
        self.arm.step(dt_s)


def make_rig(source: Iterable[Frame] | FrameSource | None = None, fps: float = 30.0,
             width: int = 424, height: int = 240) -> MockRig:
    clock = ManualClock()
    hand = MockHand(clock)
    arm = MockArm(clock)
    rig = MockRig(clock, None, hand, arm, MockForce(hand), MockFeeder())  # type: ignore[arg-type]
    rig.camera = MockCamera(clock, source, fps, width, height, on_tick=rig.step)
    return rig


def cell_from_rig(rig: MockRig, name: str = "mock", config: Mapping[str, Any] | None = None) -> Cell:
    cfg = config or {}
    safe = parse_safe_state(cfg) if cfg else parse_safe_state({})  # type: ignore[arg-type]
    devices = {"hand": rig.hand, "arm": rig.arm, "feeder": rig.feeder}
    return Cell(name, rig.camera, rig.hand, rig.arm, rig.clock, rig.force, rig.feeder, safe,
                dict(cfg), MockTruth(devices))


_MOCK_KEYS = ("kind", "cell", "description", "camera", "safe_state", "_path")


def make_mock_cell(config: Mapping[str, Any]) -> Cell:
    """The mock cell from a config (`kind: mock`): camera width/height/fps, safe_state."""
    file = str(config.get("_path", "<cell>"))
    cam = config.get("camera", {}) or {}
    if not isinstance(cam, Mapping):
        raise CellConfigError(Problem(loc_of(config, "camera"), f"camera must be a mapping, got {cam!r}",
                                      key="camera"))
    problems = check_keys(config, _MOCK_KEYS, file) + check_keys(
        cam, ("width", "height", "fps", "scene"), file, "camera.")
    for name, integer in (("width", True), ("height", True), ("fps", False)):
        v = cam.get(name, 1)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0 or (integer and v != int(v)):
            problems.append(Problem(loc_of(cam, name), f"camera.{name} must be a positive "
                                    f"{'integer' if integer else 'number'}, got {v!r}", key=f"camera.{name}"))
    if problems:
        raise CellConfigError(problems)
    rig = make_rig(fps=float(cam.get("fps", 30.0)), width=int(cam.get("width", 424)),
                   height=int(cam.get("height", 240)))
    scene = cam.get("scene", "blank")
    if scene == "synthetic":
        from drivers.mock_scene import attach_synthetic_scene

        attach_synthetic_scene(rig)
    return cell_from_rig(rig, str(config.get("cell", "mock")), config)
