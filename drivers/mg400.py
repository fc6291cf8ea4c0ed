"""DOBOT MG400 over its TCP/IP protocol with plain sockets (hardware.md §3, controller V1.5/V1.6).

Three clients: dashboard (29999: enable, disable, clear error, speed factor, queries, stop),
motion (30003: queued MovL / MovJ) and feedback (30004: one 1440-byte packet every 8 ms, read by
a thread and validated with its TestValue). Moves are non-blocking: a `Motion` is done when the
feedback shows the tool at the target with the robot no longer running. Every reply's ErrorID is
checked; robot mode 9 becomes a `DeviceFault` carrying the GetErrorID codes.

Reconnect policy: a dropped connection is always reported (the next call raises
`ConnectionLost` once), and the link is re-established on demand, up to `reconnect_attempts`
times, so the safe state's `stop()` still reaches the robot. A motion command whose reply was lost
is never re-sent (it may have been queued); dashboard requests are idempotent and are.
"""

from __future__ import annotations

import logging
import math
import re
import socket
import struct
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from drivers.protocols import Clock
from vfgrasp_bt.core.errors import ConnectionLost, DeviceError, DeviceFault, DeviceTimeout
from vfgrasp_bt.core.types import ArmMode, ArmState, Pose

log = logging.getLogger(__name__)

PACKET_BYTES = 1440
TEST_VALUE = 0x0123456789ABCDEF
ROBOT_MODES = {1: "init", 2: "brake open", 3: "power status", 4: "disabled", 5: "enabled (idle)",
               6: "backdrive", 7: "running", 8: "recording", 9: "error", 10: "pause", 11: "jog"}
ARM_MODES = {4: ArmMode.DISABLED, 1: ArmMode.DISABLED, 2: ArmMode.DISABLED, 3: ArmMode.DISABLED,
             5: ArmMode.IDLE, 6: ArmMode.IDLE, 8: ArmMode.IDLE, 10: ArmMode.IDLE,
             7: ArmMode.MOVING, 11: ArmMode.MOVING, 9: ArmMode.ERROR}
ERROR_IDS = {0: "ok", -1: "failed", -10000: "unknown command", -20000: "wrong parameter count"}
_REPLY = re.compile(r"^\s*(-?\d+),\{(.*)\},([A-Za-z]\w*)\((.*)\);?\s*$", re.S)


def describe_error_id(error_id: int) -> str:
    if error_id in ERROR_IDS:
        return ERROR_IDS[error_id]
    if -30010 < error_id <= -30001:
        return f"parameter {-error_id - 30000} has the wrong type"
    if -40010 < error_id <= -40001:
        return f"parameter {-error_id - 40000} is out of range"
    return "unknown error"


@dataclass(frozen=True)
class MG400Settings:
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
class Reply:
    error_id: int
    values: str
    name: str

    def numbers(self) -> list[float]:
        return [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?", self.values)]


@dataclass(frozen=True)
class Feedback:
    """The fields of one real-time packet the driver uses."""

    robot_mode: int
    timestamp_ms: int
    speed_scaling: float
    joints_deg: tuple[float, float, float, float]
    pose: Pose
    enabled: bool
    error_status: bool
    robot_type: int
    digital_inputs: int
    digital_outputs: int


@dataclass(frozen=True)
class ArmProbe:
    robot_mode: int
    mode_name: str
    errors: str
    pose: Pose
    feedback: Feedback | str  # the parsed packet, or what went wrong reading it


def parse_feedback(data: bytes) -> Feedback:
    """Parse a 1440-byte packet; raises ValueError when its size or TestValue is wrong."""
    if len(data) != PACKET_BYTES:
        raise ValueError(f"feedback packet is {len(data)} bytes, expected {PACKET_BYTES}")
    (size,) = struct.unpack_from("<H", data, 0)
    (test_value,) = struct.unpack_from("<Q", data, 48)
    if test_value != TEST_VALUE:
        raise ValueError(f"feedback TestValue 0x{test_value:016X} != 0x{TEST_VALUE:016X}")
    if size != PACKET_BYTES:
        raise ValueError(f"feedback MessageSize {size} != {PACKET_BYTES}")
    di, do, mode, ts = struct.unpack_from("<QQQQ", data, 8)
    (speed,) = struct.unpack_from("<d", data, 64)
    q = struct.unpack_from("<6d", data, 432)
    tool = struct.unpack_from("<6d", data, 624)
    return Feedback(robot_mode=mode, timestamp_ms=ts, speed_scaling=speed, joints_deg=q[:4],
                    pose=Pose(*tool[:4]), enabled=bool(data[1026]), error_status=bool(data[1029]),
                    robot_type=data[1031], digital_inputs=di, digital_outputs=do)


def _num(v: float) -> str:
    return f"{v:.6f}"  # the vendor's client formats numbers with six decimals (hardware.md §5)


class _Link:
    """One request/reply TCP client (dashboard or motion) that reconnects on demand."""

    def __init__(self, arm: MG400Arm, role: str, port: int):
        self.arm, self.role, self.port = arm, role, port
        self.sock: socket.socket | None = None
        self.lock = threading.Lock()
        self.buf = b""

    def open(self) -> None:
        self.close()
        s = self.arm.settings
        try:
            sock = socket.create_connection((s.host, self.port), timeout=s.connect_timeout_s)
        except OSError as e:
            raise ConnectionLost(self.arm.device, f"cannot connect to the {self.role} port {self.port}: "
                                 f"{e.strerror or e}") from None
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.settimeout(s.reply_timeout_s)
        self.sock, self.buf = sock, b""

    def close(self) -> None:
        if self.sock is not None:
            try:
                self.sock.close()
            except OSError:
                pass
        self.sock = None

    def _exchange(self, request: str) -> str:
        if self.sock is None:
            raise OSError("not connected")
        self.sock.sendall(request.encode("ascii"))
        while b";" not in self.buf:
            chunk = self.sock.recv(1024)
            if not chunk:
                raise OSError("connection closed by the robot")
            self.buf += chunk
        reply, _, self.buf = self.buf.partition(b";")
        return reply.decode("ascii", "replace") + ";"

    def request(self, request: str, resend: bool) -> Reply:
        with self.lock:
            attempts = self.arm.settings.reconnect_attempts
            for attempt in range(attempts + 1):
                try:
                    text = self._exchange(request)
                    break
                except TimeoutError:
                    raise DeviceTimeout(self.arm.device, f"{request}: no reply on the {self.role} port "
                                        f"within {self.arm.settings.reply_timeout_s:g} s") from None
                except OSError as e:
                    dropped = self.sock is not None
                    self.arm.reconnects += 1
                    if attempt == attempts:
                        raise ConnectionLost(self.arm.device, f"{request}: {self.role} connection lost "
                                             f"({e}); {attempts} reconnects failed") from None
                    if attempt:
                        self.arm.sleep(self.arm.settings.reconnect_delay_s)
                    try:
                        self.open()
                    except ConnectionLost:
                        continue
                    if dropped and not resend:
                        raise ConnectionLost(self.arm.device, f"{request}: {self.role} connection dropped "
                                             "before the reply; reconnected, the command was not re-sent") \
                            from None
        m = _REPLY.match(text)
        if not m:
            raise DeviceFault(self.arm.device, f"{request}: unreadable reply {text!r}")
        reply = Reply(int(m.group(1)), m.group(2), m.group(3))
        if reply.error_id != 0:
            raise DeviceFault(self.arm.device, f"{request} refused: ErrorID {reply.error_id} "
                              f"({describe_error_id(reply.error_id)})")
        return reply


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
        self.dashboard = _Link(self, "dashboard", settings.dashboard_port)
        self.motion = _Link(self, "motion", settings.motion_port)
        self.reconnects = 0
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
        try:
            sock = socket.create_connection((s.host, s.feedback_port), timeout=s.connect_timeout_s)
        except OSError as e:
            raise ConnectionLost(self.device, f"cannot connect to the feedback port {s.feedback_port}: "
                                 f"{e.strerror or e}") from None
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
                    self.reconnects += 1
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
        args = [_num(v) for v in pose.as_tuple()]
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
