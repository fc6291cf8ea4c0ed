"""DOBOT MG400 over its TCP/IP protocol with plain sockets (docs/hardware.md §3, controller V1.5/V1.6).

Three clients: dashboard (29999: enable, disable, clear error, speed factor, queries, stop),
motion (30003: queued MovL / MovJ) and feedback (30004: one 1440-byte packet every 8 ms, read by
a thread and validated with its TestValue). Moves are non-blocking: a `Motion` is done when the
feedback shows the tool at the target with the robot no longer running. Every reply's ErrorID is
checked; robot mode 9 becomes a `DeviceFault` carrying the GetErrorID codes.

Reconnect policy: a dropped connection is always reported (the next call raises
`ConnectionLost` once), and the link is re-established on demand, up to `reconnect_attempts`
times, so the safe state's `stop()` still reaches the robot. A motion command whose reply was lost
is never re-sent (it may have been queued); dashboard requests are idempotent and are.

The protocol (replies, ErrorIDs, robot modes, the feedback packet) and the dashboard / motion
client (`CommandLink`) are `drivers.mg400_protocol`.
"""

from __future__ import annotations

import logging
import math
import socket
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from drivers.mg400_protocol import (
    ARM_MODES,
    PACKET_BYTES,
    ROBOT_MODES,
    CommandLink,
    Feedback,
    connect,
    format_number,
    parse_feedback,
)
from drivers.protocols import Clock
from vfgrasp_bt.core.errors import ConnectionLost, DeviceError, DeviceFault, DeviceTimeout
from vfgrasp_bt.core.types import ArmMode, ArmState, Pose

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class MG400Settings:
    """Where the controller is, the driver's timeouts and limits, and its reconnect policy."""

    host: str = "192.168.1.6"
    dashboard_port: int = 29999
    motion_port: int = 30003
    feedback_port: int = 30004
    connect_timeout_s: float = 2.0
    reply_timeout_s: float = 2.0
    feedback_timeout_s: float = 0.5
    speed_factor: int = 50
    max_linear_speed_mm_s: float = 500.0
    max_linear_accel_mm_s2: float = 2000.0
    arrival_tolerance_mm: float = 0.5
    arrival_tolerance_deg: float = 0.5
    enable_on_connect: bool = True
    payload_kg: float = 0.0
    reconnect_attempts: int = 3
    reconnect_delay_s: float = 0.2
    name: str = "arm"


@dataclass(frozen=True)
class ArmProbe:
    """What a read-only probe found (for `vfgrasp doctor`)."""

    robot_mode: int
    mode_name: str
    errors: str
    pose: Pose
    feedback: Feedback | str  # the parsed packet, or what went wrong reading it


class MG400Motion:
    """A queued move; done once the feedback shows arrival, an error, or a stop."""

    def __init__(self, arm: MG400Arm, target: Pose, seq: int):
        self.arm, self.target, self.seq = arm, target, seq
        self.arrived = False
        self._error: str | None = None

    def _check(self, fb: Feedback) -> None:
        s = self.arm.settings
        if (fb.pose.distance_mm(self.target) <= s.arrival_tolerance_mm
                and abs(fb.pose.r_deg - self.target.r_deg) <= s.arrival_tolerance_deg):
            self.arrived = True

    def done(self) -> bool:
        arm = self.arm
        with arm._cv:
            if self._error is not None:
                return True
            fb, lost = arm._feedback, arm._lost
            stopped = arm._stopped_seq >= self.seq and not self.arrived
            later = arm._seq > self.seq
        if stopped:
            self._error = "stopped before arrival"
        elif fb is not None and fb.robot_mode == 9:
            self._error = f"robot in error mode during the move: {arm.error_text()}"
        elif lost:
            self._error = lost
        if self._error is not None:
            return True
        return self.arrived and (later or (fb is not None and fb.robot_mode != 7))

    def cancel(self) -> None:
        """The MG400 cannot drop one queued move: cancelling stops the arm and clears its queue."""
        if not self.done():
            self.arm.stop()
            self._error = "cancelled"

    @property
    def error(self) -> str | None:
        self.done()
        return self._error


class MG400Arm:
    """An `Arm` for the MG400; `wait_for_feedback` lets tests and `advance` follow the 8 ms stream."""

    def __init__(self, settings: MG400Settings, clock: Clock | None = None,
                 sleep: Callable[[float], None] = time.sleep):
        self.settings = settings
        self.clock = clock
        self.sleep = sleep
        self.device = f"{settings.name} (MG400 {settings.host})"
        self.dashboard = CommandLink(self.device, "dashboard", settings.dashboard_port, settings, sleep)
        self.motion = CommandLink(self.device, "motion", settings.motion_port, settings, sleep)
        self.feedback_reconnects = 0
        self.bad_packets = 0
        self.packets = 0
        self._cv = threading.Condition()
        self._feedback: Feedback | None = None
        self._last_packet_t = 0.0
        self._lost: str | None = None
        self._error_ids: str | None = None
        self._motions: list[MG400Motion] = []
        self._seq = 0
        self._stopped_seq = 0
        self._thread: threading.Thread | None = None
        self._feedback_sock: socket.socket | None = None
        self._closing = threading.Event()

    @property
    def reconnects(self) -> int:
        """Reconnect attempts of all three connections."""
        return self.dashboard.reconnects + self.motion.reconnects + self.feedback_reconnects

    def connect(self) -> None:
        self._closing.clear()
        self.dashboard.open()
        self.motion.open()
        self._open_feedback()
        self._thread = threading.Thread(target=self._read_feedback, name="mg400-feedback", daemon=True)
        self._thread.start()
        if not self.wait_for_feedback(1, timeout_s=self.settings.connect_timeout_s):
            raise DeviceTimeout(self.device, f"no feedback packet on port {self.settings.feedback_port} "
                                f"within {self.settings.connect_timeout_s:g} s")
        mode = self.robot_mode()
        if mode == 9:
            raise DeviceFault(self.device, f"robot in error mode (9): {self.error_text(refresh=True)}; "
                              "fix the cause, then ClearError (vfgrasp doctor shows it)")
        if self.settings.enable_on_connect and mode != 5:
            self.enable()
            with self._cv:
                enabled = self._cv.wait_for(
                    lambda: self._feedback is not None and self._feedback.robot_mode in (5, 7),
                    timeout=self.settings.connect_timeout_s)
            if not enabled:
                raise DeviceFault(self.device, f"EnableRobot() accepted but the robot is still "
                                  f"{ROBOT_MODES.get(self.robot_mode(), 'in an unknown mode')}")
        self.set_speed_factor(self.settings.speed_factor)

    def close(self) -> None:
        self._closing.set()
        if self._feedback_sock is not None:
            try:
                self._feedback_sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            self._feedback_sock.close()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self.dashboard.close()
        self.motion.close()

    def _open_feedback(self) -> None:
        s = self.settings
        sock = connect(self.device, "feedback", s.host, s.feedback_port, s.connect_timeout_s)
        sock.settimeout(s.feedback_timeout_s)
        self._feedback_sock = sock

    def _read_feedback(self) -> None:
        buf = bytearray()
        failures = 0
        while not self._closing.is_set():
            sock = self._feedback_sock
            try:
                chunk = sock.recv(PACKET_BYTES - len(buf)) if sock else b""
                if not chunk:
                    raise OSError("connection closed by the robot")
            except TimeoutError:
                continue
            except OSError as e:
                if self._closing.is_set():
                    return
                with self._cv:
                    self._lost = f"feedback connection (port {self.settings.feedback_port}) dropped: {e}"
                    self._cv.notify_all()
                buf.clear()
                failures += 1
                if failures > self.settings.reconnect_attempts:
                    return
                self.sleep(self.settings.reconnect_delay_s if failures > 1 else 0.0)
                try:
                    self._open_feedback()
                    self.feedback_reconnects += 1
                    failures = 0
                except ConnectionLost:
                    self._feedback_sock = None
                continue
            buf.extend(chunk)
            if len(buf) < PACKET_BYTES:
                continue
            try:
                fb = parse_feedback(bytes(buf))
            except ValueError as e:
                self.bad_packets += 1
                log.warning("%s: %s (%d bad packets)", self.device, e, self.bad_packets)
                buf.clear()
                continue
            buf.clear()
            with self._cv:
                self._feedback = fb
                self._last_packet_t = time.monotonic()
                self.packets += 1
                for m in self._motions:
                    m._check(fb)
                self._motions = [m for m in self._motions if not m.arrived or m.seq == self._seq]
                if fb.robot_mode != 9:
                    self._error_ids = None
                self._cv.notify_all()

    def wait_for_feedback(self, packets: int = 1, timeout_s: float = 1.0) -> bool:
        """Block until `packets` more feedback packets arrived (False on timeout)."""
        with self._cv:
            goal = self.packets + packets
            return self._cv.wait_for(lambda: self.packets >= goal, timeout=timeout_s)

    def _fresh(self) -> Feedback:
        with self._cv:
            if self._lost:
                lost, self._lost = self._lost, None
                raise ConnectionLost(self.device, lost)
            fb = self._feedback
            age = time.monotonic() - self._last_packet_t
        if fb is None:
            raise DeviceError(self.device, "no feedback yet: connect() first")
        if age > self.settings.feedback_timeout_s:
            raise DeviceTimeout(self.device, f"no feedback packet for {age:.2f} s "
                                f"(limit {self.settings.feedback_timeout_s:g} s)")
        return fb

    def feedback(self) -> Feedback | None:
        """The latest parsed packet, without any checks (for diagnostics)."""
        with self._cv:
            return self._feedback

    def error_text(self, refresh: bool = False) -> str:
        """The controller's error codes from GetErrorID (fetched once per error episode)."""
        if self._error_ids is None or refresh:
            try:
                reply = self.dashboard.request("GetErrorID()", resend=True)
                ids = [int(n) for n in reply.numbers()]
                self._error_ids = (f"GetErrorID codes {ids}" if ids else "GetErrorID reports no codes") \
                    + f" (raw {reply.values})"
            except DeviceError as e:
                return f"GetErrorID failed: {e.message}"
        return self._error_ids

    def robot_mode(self) -> int:
        reply = self.dashboard.request("RobotMode()", resend=True)
        return int(reply.numbers()[0])

    def enable(self) -> None:
        load = f"{self.settings.payload_kg:g}" if self.settings.payload_kg else ""
        self.dashboard.request(f"EnableRobot({load})", resend=True)

    def disable(self) -> None:
        self.dashboard.request("DisableRobot()", resend=True)

    def clear_error(self) -> None:
        self.dashboard.request("ClearError()", resend=True)
        with self._cv:
            self._error_ids = None

    def set_speed_factor(self, percent: int) -> None:
        self.dashboard.request(f"SpeedFactor({int(percent)})", resend=True)
        self._speed_factor = int(percent)

    def get_pose(self) -> Pose:
        """The pose by dashboard query (4 or, on older firmware, 6 values)."""
        values = self.dashboard.request("GetPose()", resend=True).numbers()
        if len(values) not in (4, 6):
            raise DeviceFault(self.device, f"GetPose() gave {len(values)} values, expected 4 or 6")
        return Pose(*values[:4])

    def _percent(self, value: float, maximum: float, what: str) -> int:
        factor = getattr(self, "_speed_factor", self.settings.speed_factor) / 100.0
        pct = 100.0 * value / (maximum * factor)
        if pct > 100.0:
            log.warning("%s: %s %.0f is over the arm's %.0f at speed factor %.0f %%: capped",
                        self.device, what, value, maximum * factor, factor * 100)
        return int(min(100, max(1, math.ceil(pct))))

    def move_to(self, pose: Pose, speed_mm_s: float, accel_mm_s2: float | None = None,
                joint: bool = False) -> MG400Motion:
        """Queue a MovL (or MovJ with `joint`); returns at once."""
        fb = self._fresh()
        if fb.robot_mode == 9:
            raise DeviceFault(self.device, f"robot in error mode (9): {self.error_text()}")
        if speed_mm_s <= 0:
            raise ValueError(f"speed {speed_mm_s} mm/s must be positive")
        name, sk, ak = ("MovJ", "SpeedJ", "AccJ") if joint else ("MovL", "SpeedL", "AccL")
        args = [format_number(v) for v in pose.as_tuple()]
        args.append(f"{sk}={self._percent(speed_mm_s, self.settings.max_linear_speed_mm_s, 'speed mm/s')}")
        if accel_mm_s2 is not None:
            args.append(f"{ak}={self._percent(accel_mm_s2, self.settings.max_linear_accel_mm_s2, 'accel')}")
        with self._cv:
            self._seq += 1
            motion = MG400Motion(self, pose, self._seq)
            motion._check(fb)
            self._motions.append(motion)
        try:
            self.motion.request(f"{name}({','.join(args)})", resend=False)
        except DeviceError as e:
            motion._error = e.message
            raise
        return motion

    def pose(self) -> Pose:
        return self._fresh().pose

    def stop(self) -> None:
        """ResetRobot: stop now and clear the controller's queue."""
        with self._cv:
            self._stopped_seq = self._seq
        self.dashboard.request("ResetRobot()", resend=True)

    def probe(self) -> ArmProbe:
        """Read-only look (no enable, no motion): mode, error codes, pose, one feedback packet."""
        self.dashboard.open()
        try:
            mode = self.robot_mode()
            errors = self.error_text(refresh=True) if mode == 9 else "none"
            pose = self.get_pose()
            self._open_feedback()
            sock = self._feedback_sock
            buf = b""
            try:
                while len(buf) < PACKET_BYTES:
                    chunk = sock.recv(PACKET_BYTES - len(buf)) if sock else b""
                    if not chunk:
                        raise OSError("connection closed")
                    buf += chunk
                fb: Feedback | str = parse_feedback(buf)
            except (OSError, ValueError) as e:
                fb = f"feedback port {self.settings.feedback_port}: {e}"
            finally:
                if sock is not None:
                    sock.close()
                self._feedback_sock = None
        finally:
            self.dashboard.close()
        return ArmProbe(mode, ROBOT_MODES.get(mode, "unknown"), errors, pose, fb)

    def state(self) -> ArmState:
        fb = self._fresh()
        if fb.robot_mode == 9:
            raise DeviceFault(self.device, f"robot in error mode (9): {self.error_text()}; "
                              "fix the cause, then ClearError")
        mode = ARM_MODES.get(fb.robot_mode, ArmMode.IDLE)
        return ArmState(fb.pose, mode, None, self.clock.now() if self.clock else fb.timestamp_ms / 1000.0)
