"""The simulated cell's devices: thin views of one `SimWorld`, implementing drivers/protocols.py.

Lockstep: only `SimCamera.read` moves time (one frame period). Hand commands take effect at
`flush()` (the runner's act step) and are applied by the next read; arm moves are planned when
they start and followed exactly (a position-controlled, non-back-drivable arm).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from drivers.sim.noise import DepthNoise
from drivers.sim.world import ArmMove, SimWorld
from vfgrasp_bt.core.errors import DeviceError
from vfgrasp_bt.core.types import FINGERS, ArmMode, ArmState, FingerState, Frame, HandState, Intrinsics, Pose

DEPTH_SCALE_M = 1e-4
"""D405 default depth units (docs/hardware.md §4)."""

D405_MIN_Z_M = {(424, 240): 0.040, (640, 480): 0.055, (848, 480): 0.070}
"""Minimum range per resolution (docs/hardware.md §4; 640x480 taken from the 640x360 figure)."""


class SimClock:
    """The cell clock: simulated time."""

    def __init__(self, world: SimWorld):
        self.world = world

    def now(self) -> float:
        return self.world.time_s


class SimCamera:
    """D405-like RGB-D camera on the wrist: uint16 depth in 1e-4 m units, 0 = no measurement."""

    def __init__(self, world: SimWorld, noise: DepthNoise | None = None):
        self.world = world
        self.noise = noise
        self._started = False
        i = world.intrinsics
        self.min_z_m = D405_MIN_Z_M[(i.width, i.height)]

    @property
    def intrinsics(self) -> Intrinsics:
        return self.world.intrinsics

    def start(self) -> None:
        self._started = True

    def stop(self) -> None:
        self._started = False

    def read(self, timeout_s: float) -> Frame:
        """Advance the world one frame period, then render colour and depth in one pass."""
        if not self._started:
            raise DeviceError("sim camera", "read() before start()")
        w = self.world
        w.advance_frame()
        bgr, depth_m = w.render()
        if self.noise is not None:
            depth_m = self.noise.apply(depth_m, w.seed, w.frame_index)
        depth_m = np.where(depth_m < self.min_z_m, 0.0, depth_m)
        depth = np.clip(np.rint(depth_m / DEPTH_SCALE_M), 0, 65535).astype(np.uint16)
        return Frame(bgr, depth, DEPTH_SCALE_M, w.intrinsics, w.time_s, w.frame_index)


class SimHand:
    """T-42-like hand: closure 0 (open) .. 1 (closed) per finger drives the tendon target; the
    current limit caps the tendon force (ServoModel); state comes from the tendon and actuator.
    A cap (`cap_current_ma`, the recipe's limit) bounds the current limit like a servo's Current
    Limit register bounds its Goal Current."""

    fingers: tuple[str, ...] = FINGERS

    def __init__(self, world: SimWorld):
        self.world = world
        self._pending: dict[str, float] = {}
        self._pending_limit: float | None = None
        self._pending_torque: bool | None = None
        self._connected = False
        self._cap_ma = world.servo.max_limit_ma

    def connect(self) -> None:
        self._connected = True

    def command(self, closure: Mapping[str, float]) -> None:
        for name, value in closure.items():
            if name not in self.fingers:
                raise DeviceError("sim hand", f"unknown finger '{name}' (fingers: left, right)")
            self._pending[name] = float(np.clip(value, 0.0, 1.0))
        self._pending_torque = True

    def set_current_limit_ma(self, current_ma: float) -> None:
        if not current_ma > 0:
            raise DeviceError("sim hand", f"current limit {current_ma} mA must be positive")
        self._pending_limit = min(float(current_ma), self._cap_ma)

    def cap_current_ma(self, current_ma: float) -> None:
        """The most current the hand may hold from now on: the present limit (the servo's default
        before any is set) is lowered to it at once, not at the next flush, so a cap set before
        `connect` holds from the first frame; later limits are capped at it."""
        if not current_ma > 0:
            raise DeviceError("sim hand", f"current cap {current_ma} mA must be positive")
        self._cap_ma = min(float(current_ma), self.world.servo.max_limit_ma)
        self.world.current_limit_ma = min(self.world.current_limit_ma, self._cap_ma)
        if self._pending_limit is not None:
            self._pending_limit = min(self._pending_limit, self._cap_ma)

    def flush(self) -> None:
        w = self.world
        if self._pending_limit is not None:
            w.current_limit_ma = self._pending_limit
            self._pending_limit = None
        if self._pending_torque is not None:
            w.torque_on = self._pending_torque
            self._pending_torque = None
        for name, value in self._pending.items():
            w.tendon_target[name] = w.length_of_closure(value)
        self._pending.clear()

    def state(self) -> HandState:
        w = self.world
        out = {}
        for f in self.fingers:
            closure = w.finger_closure(f)
            target = w.closure_of_length(w.tendon_target[f])
            setpoint = w.closure_of_length(w.tendon_setpoint[f])
            moving = w.torque_on and (abs(setpoint - target) > 1e-4 or w.finger_speed_per_s(f) > 0.02)
            current = w.servo.current_ma(w.finger_tendon_force_n(f)) if w.torque_on else 0.0
            out[f] = FingerState(closure=closure, current_ma=current, moving=bool(moving))
        return HandState(out, w.time_s)

    def hold(self) -> None:
        """Keep the present closure (at whatever current limit is set)."""
        self._pending = {f: self.world.finger_closure(f) for f in self.fingers}
        self._pending_torque = True
        # the setpoint jumps to the present closure at once: holding must not keep squeezing
        for f in self.fingers:
            self.world.tendon_setpoint[f] = float(self.world.data.ten_length[self.world.tendon_id[f]])

    def open(self) -> None:
        self.command({f: 0.0 for f in self.fingers})

    def relax(self) -> None:
        self._pending.clear()
        self._pending_torque = False

    def close(self) -> None:
        self._connected = False


class SimMotion:
    """A move handed out by `SimArm.move_to`."""

    def __init__(self, move: ArmMove, arm: SimArm):
        self.move = move
        self._arm = arm

    def done(self) -> bool:
        return self.move.finished or self.move.cancelled

    def cancel(self) -> None:
        self._arm.cancel(self.move)

    @property
    def error(self) -> str | None:
        return self.move.error


class SimArm:
    """Four-axis (x, y, z, r) stand-in with MG400-like limits; moves queue like the MG400's."""

    def __init__(self, world: SimWorld):
        self.world = world
        self._connected = False
        self.last_error: str | None = None

    def connect(self) -> None:
        self._connected = True

    def _reject(self, reason: str) -> SimMotion:
        move = ArmMove(np.zeros(4), 0.0, 0.0, finished=True, error=reason)
        self.last_error = reason
        return SimMotion(move, self)

    def move_to(self, pose: Pose, speed_mm_s: float, accel_mm_s2: float | None = None) -> SimMotion:
        lim = self.world.limits
        if not all(np.isfinite(pose.as_tuple())):
            return self._reject(f"target {pose} is not finite")
        if not speed_mm_s > 0:
            return self._reject(f"speed {speed_mm_s} mm/s must be positive")
        if accel_mm_s2 is not None and not accel_mm_s2 > 0:
            return self._reject(f"acceleration {accel_mm_s2} mm/s^2 must be positive")
        reach = float(np.hypot(pose.x_mm, pose.y_mm))
        if not lim.reach_min_mm <= reach <= lim.reach_max_mm:
            return self._reject(f"target {pose} out of reach: {reach:.0f} mm from the base, allowed "
                                f"{lim.reach_min_mm:g}-{lim.reach_max_mm:g} mm")
        if not lim.z_min_mm <= pose.z_mm <= lim.z_max_mm:
            return self._reject(f"target z {pose.z_mm:g} mm outside {lim.z_min_mm:g}-{lim.z_max_mm:g} mm")
        speed = min(float(speed_mm_s), lim.max_speed_mm_s)
        accel = min(float(accel_mm_s2 or lim.default_accel_mm_s2), lim.max_accel_mm_s2)
        move = ArmMove(np.array(pose.as_tuple(), dtype=float), speed, accel)
        self.world.queue_move(move)
        self.last_error = None
        return SimMotion(move, self)

    def cancel(self, move: ArmMove) -> None:
        q = self.world.queue
        if move in q and q[0] is not move:
            q.remove(move)
            move.cancelled = True
            move.error = "cancelled"
        elif move in q:
            self.world.brake("cancelled")

    def pose(self) -> Pose:
        x, y, z, r = (float(v) for v in self.world.arm.pose)
        return Pose(x, y, z, r)

    def stop(self) -> None:
        self.world.brake("stopped")

    def state(self) -> ArmState:
        mode = ArmMode.MOVING if self.world.arm_moving else ArmMode.IDLE
        return ArmState(self.pose(), mode, None, self.world.time_s)

    def close(self) -> None:
        self._connected = False


class SimForce:
    """Pad touch sensors: summed normal force on each finger's two pads, newtons."""

    def __init__(self, world: SimWorld):
        self.world = world

    def read(self) -> dict[str, float]:
        return {f: float(max(0.0, self.world.pad_force_n(f))) for f in FINGERS}


class SimFeeder:
    """The item appears below the hand between the open fingers; `remove_object` takes it away."""

    def __init__(self, world: SimWorld):
        self.world = world

    def request_object(self) -> None:
        if self.world.spec is None:
            raise DeviceError("sim feeder", "this cell has no object to feed")
        if self.world.object_present:
            self.world.remove_object()
        self.world.place_object()

    def remove_object(self) -> None:
        self.world.remove_object()
