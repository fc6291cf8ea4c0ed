"""The DOBOT MG400's TCP/IP protocol (controller V1.5/V1.6, docs/hardware.md §3): robot modes,
ErrorIDs, the `ErrorID,{values},Name(params);` reply, command number formatting, the 1440-byte
real-time feedback packet (little-endian, validated by its TestValue), and `CommandLink`, the
request/reply client of the dashboard and motion ports with its reconnect policy.
"""

from __future__ import annotations

import re
import socket
import struct
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from vfgrasp_bt.core.errors import ConnectionLost, DeviceFault, DeviceTimeout
from vfgrasp_bt.core.types import ArmMode, Pose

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
    """What an ErrorID means, e.g. -40002: "parameter 2 is out of range"."""
    if error_id in ERROR_IDS:
        return ERROR_IDS[error_id]
    if -30010 < error_id <= -30001:
        return f"parameter {-error_id - 30000} has the wrong type"
    if -40010 < error_id <= -40001:
        return f"parameter {-error_id - 40000} is out of range"
    return "unknown error"


@dataclass(frozen=True)
class Reply:
    """One parsed reply: its ErrorID, the text between the braces and the command name."""

    error_id: int
    values: str
    name: str

    def numbers(self) -> list[float]:
        """Every number in the values, in order (`{[[1,2],[]]}` gives [1.0, 2.0])."""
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


def parse_reply(text: str) -> Reply | None:
    """`ErrorID,{values},Name(params);` as a Reply; None when the text does not have that form."""
    m = _REPLY.match(text)
    return Reply(int(m.group(1)), m.group(2), m.group(3)) if m else None


def format_number(v: float) -> str:
    """A command argument as the vendor's client writes it: six decimals (docs/hardware.md §5)."""
    return f"{v:.6f}"


class LinkSettings(Protocol):
    """What a CommandLink needs of the arm's settings (`MG400Settings` has it)."""

    @property
    def host(self) -> str: ...
    @property
    def connect_timeout_s(self) -> float: ...
    @property
    def reply_timeout_s(self) -> float: ...
    @property
    def reconnect_attempts(self) -> int: ...
    @property
    def reconnect_delay_s(self) -> float: ...



def connect(device: str, role: str, host: str, port: int, timeout_s: float) -> socket.socket:
    """A TCP connection to one of the controller's ports; ConnectionLost naming the port when refused."""
    try:
        return socket.create_connection((host, port), timeout=timeout_s)
    except OSError as e:
        raise ConnectionLost(device, f"cannot connect to the {role} port {port}: {e.strerror or e}") from None

class CommandLink:
    """One request/reply TCP client (dashboard or motion) that reconnects on demand, up to
    `reconnect_attempts` times; `reconnects` counts the attempts."""

    def __init__(self, device: str, role: str, port: int, settings: LinkSettings,
                 sleep: Callable[[float], None]):
        self.device, self.role, self.port = device, role, port
        self.settings, self.sleep = settings, sleep
        self.reconnects = 0
        self.sock: socket.socket | None = None
        self.lock = threading.Lock()
        self.buf = b""

    def open(self) -> None:
        self.close()
        sock = connect(self.device, self.role, self.settings.host, self.port, self.settings.connect_timeout_s)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.settimeout(self.settings.reply_timeout_s)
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
            attempts = self.settings.reconnect_attempts
            for attempt in range(attempts + 1):
                try:
                    text = self._exchange(request)
                    break
                except TimeoutError:
                    raise DeviceTimeout(self.device, f"{request}: no reply on the {self.role} port "
                                        f"within {self.settings.reply_timeout_s:g} s") from None
                except OSError as e:
                    dropped = self.sock is not None
                    self.reconnects += 1
                    if attempt == attempts:
                        raise ConnectionLost(self.device, f"{request}: {self.role} connection lost "
                                             f"({e}); {attempts} reconnects failed") from None
                    if attempt:
                        self.sleep(self.settings.reconnect_delay_s)
                    try:
                        self.open()
                    except ConnectionLost:
                        continue
                    if dropped and not resend:
                        raise ConnectionLost(self.device, f"{request}: {self.role} connection dropped "
                                             "before the reply; reconnected, the command was not re-sent") \
                            from None
        reply = parse_reply(text)
        if reply is None:
            raise DeviceFault(self.device, f"{request}: unreadable reply {text!r}")
        if reply.error_id != 0:
            raise DeviceFault(self.device, f"{request} refused: ErrorID {reply.error_id} "
                              f"({describe_error_id(reply.error_id)})")
        return reply
