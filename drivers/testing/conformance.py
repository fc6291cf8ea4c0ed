"""Checks any driver must pass (in CI against mock, sim and emulators; on demand on hardware).

Each `check_*` exercises the protocol through its public methods only and raises
`ConformanceError` listing every problem found. `advance` is a zero-argument callable that moves
time on by about one control cycle (a camera read on the sim, a clock step on the mock, one
emulator cycle on real drivers).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from drivers.protocols import Arm, Camera, ForceSensor, Hand
from vfgrasp_bt.core.errors import DeviceTimeout
from vfgrasp_bt.core.types import ArmMode, ArmState, Frame, HandState, Pose


class ConformanceError(AssertionError):
    def __init__(self, device: str, problems: list[str]):
        self.device = device
        self.problems = problems
        super().__init__(f"{device} fails conformance:\n  - " + "\n  - ".join(problems))


class _Checker:
    def __init__(self, device: str):
        self.device = device
        self.problems: list[str] = []

    def expect(self, ok: bool, message: str) -> bool:
        if not ok:
            self.problems.append(message)
        return ok

    def done(self) -> None:
        if self.problems:
            raise ConformanceError(self.device, self.problems)


def check_frame(frame: Frame, c: _Checker, what: str = "frame") -> None:
    c.expect(isinstance(frame, Frame), f"{what} is {type(frame).__name__}, not Frame")
    if not isinstance(frame, Frame):
        return
    h, w = frame.color_bgr.shape[:2]
    c.expect(frame.color_bgr.dtype == np.uint8 and frame.color_bgr.ndim == 3
             and frame.color_bgr.shape[2] == 3, f"{what}: colour must be (H, W, 3) uint8 BGR")
    c.expect(frame.depth.dtype == np.uint16 and frame.depth.shape == (h, w),
             f"{what}: depth must be (H, W) uint16 matching colour, got {frame.depth.dtype} "
             f"{frame.depth.shape}")
    c.expect(0 < frame.depth_scale_m < 0.01, f"{what}: depth scale {frame.depth_scale_m} m is implausible")
    i = frame.intrinsics
    c.expect((i.width, i.height) == (w, h), f"{what}: intrinsics {i.width}x{i.height} != image {w}x{h}")
    c.expect(i.fx > 0 and i.fy > 0 and 0 <= i.ppx < w and 0 <= i.ppy < h,
             f"{what}: implausible intrinsics {i}")
    c.expect(math.isfinite(frame.timestamp_s), f"{what}: timestamp is not finite")


def check_camera(camera: Camera, frames: int = 3, timeout_s: float = 2.0) -> None:
    """Start, read a few frames (strictly increasing index and timestamp), stop."""
    c = _Checker(f"camera {type(camera).__name__}")
    camera.start()
    try:
        last: Frame | None = None
        for n in range(frames):
            try:
                f = camera.read(timeout_s)
            except DeviceTimeout as e:
                c.expect(False, f"frame {n}: no frame within {timeout_s:g} s ({e})")
                break
            check_frame(f, c, f"frame {n}")
            if not isinstance(f, Frame):
                continue
            if last is not None:
                c.expect(f.index > last.index, f"frame index did not increase ({last.index} -> {f.index})")
                c.expect(f.timestamp_s > last.timestamp_s,
                         f"timestamp did not increase ({last.timestamp_s} -> {f.timestamp_s})")
            last = f
        if last is not None:
            c.expect(camera.intrinsics == last.intrinsics, "camera.intrinsics differs from the frames'")
    finally:
        camera.stop()
    c.done()


def check_hand(hand: Hand, advance: Callable[[], None], steps: int = 400) -> None:
    """Fingers named, state well-formed, a close command is followed, hold keeps the closure."""
    c = _Checker(f"hand {type(hand).__name__}")
    c.expect(tuple(hand.fingers) == ("left", "right"), f"fingers must be ('left', 'right'), got {hand.fingers}")
    hand.open()
    hand.flush()
    for _ in range(steps // 4):
        advance()
    s0 = hand.state()
    c.expect(isinstance(s0, HandState), f"state() returned {type(s0).__name__}, not HandState")
    if not isinstance(s0, HandState):
        c.done()
    if not c.expect(set(s0.fingers) == set(hand.fingers),
                    f"state() must report every finger of {tuple(hand.fingers)}, got {tuple(s0.fingers)}"):
        c.done()
    for name, f in s0.fingers.items():
        c.expect(-0.05 <= f.closure <= 1.05, f"{name}: closure {f.closure} outside [0, 1]")
        c.expect(math.isfinite(f.current_ma), f"{name}: current is not finite")
    target = {name: min(1.0, s0.closure(name) + 0.3) for name in hand.fingers}
    hand.command(target)
    hand.flush()
    moved = False
    for _ in range(steps):
        advance()
        hand.flush()
        s = hand.state()
        if all(s.closure(n) >= s0.closure(n) + 0.1 for n in hand.fingers):
            moved = True
            break
    c.expect(moved, f"fingers did not close towards {target} (at {hand.state().fingers})")
    hand.hold()
    hand.flush()
    held = hand.state()
    for _ in range(10):
        advance()
        hand.flush()
    after = hand.state()
    for n in hand.fingers:
        c.expect(abs(after.closure(n) - held.closure(n)) < 0.05,
                 f"{n}: hold() did not keep the closure ({held.closure(n):.3f} -> {after.closure(n):.3f})")
    hand.set_current_limit_ma(100.0)
    hand.open()
    hand.flush()
    for _ in range(steps // 4):
        advance()
    c.done()


def check_arm(arm: Arm, advance: Callable[[], None], steps: int = 2000, distance_mm: float = 20.0) -> None:
    """A short move arrives (done, no error, near target); stop() halts a move in progress."""
    c = _Checker(f"arm {type(arm).__name__}")
    s = arm.state()
    c.expect(isinstance(s, ArmState), f"state() returned {type(s).__name__}, not ArmState")
    p0 = arm.pose()
    c.expect(isinstance(p0, Pose), f"pose() returned {type(p0).__name__}, not Pose")
    target = p0.offset(dz_mm=distance_mm)
    m = arm.move_to(target, speed_mm_s=100.0)
    arrived = False
    for _ in range(steps):
        advance()
        if m.done():
            arrived = True
            break
    c.expect(arrived, f"move to {target} not done after {steps} cycles (at {arm.pose()})")
    if arrived:
        c.expect(m.error is None, f"move finished with error {m.error}")
        c.expect(arm.pose().distance_mm(target) < 2.0, f"arrived at {arm.pose()}, target {target}")
    m2 = arm.move_to(p0, speed_mm_s=20.0)
    for _ in range(3):
        advance()
    arm.stop()
    # a real arm decelerates and its reported pose lags by a feedback period: let it settle first
    for _ in range(5):
        advance()
    stopped = arm.pose()
    for _ in range(20):
        advance()
    c.expect(arm.pose().distance_mm(stopped) < 1.0,
             f"arm kept moving after stop() ({stopped} -> {arm.pose()})")
    c.expect(m2.done() or m2.error is not None, "a stopped move must report done or an error")
    c.expect(arm.state().mode != ArmMode.MOVING, "arm state still MOVING after stop()")
    m3 = arm.move_to(p0, speed_mm_s=100.0)
    for _ in range(steps):
        advance()
        if m3.done():
            break
    c.done()


def check_force(force: ForceSensor, fingers: tuple[str, ...] = ("left", "right")) -> None:
    c = _Checker(f"force {type(force).__name__}")
    r = force.read()
    c.expect(isinstance(r, dict) and set(r) == set(fingers), f"read() must give one value per finger, got {r}")
    for k, v in (r.items() if isinstance(r, dict) else ()):
        c.expect(isinstance(v, float) and math.isfinite(v) and v >= -1e-6,
                 f"{k}: force {v!r} N is not a finite float >= 0")
    c.done()


def check_cell(cell) -> None:
    """Every device of a lockstep cell (mock, sim): time advances by camera reads."""
    cell.camera.start()
    check_camera(cell.camera)
    cell.camera.start()

    def advance() -> None:
        try:
            cell.camera.read(2.0)
        except DeviceTimeout:
            pass
        cell.act()

    t0 = cell.clock.now()
    advance()
    c = _Checker(f"cell {cell.name}")
    c.expect(cell.clock.now() > t0, "the clock did not advance with a camera read")
    c.done()
    check_hand(cell.hand, advance)
    check_arm(cell.arm, advance)
    if cell.force is not None:
        check_force(cell.force, tuple(cell.hand.fingers))
