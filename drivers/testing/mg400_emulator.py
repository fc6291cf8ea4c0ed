"""A DOBOT MG400 TCP/IP emulator on loopback (test infrastructure; facts: docs/hardware.md §3).

Three listening ports like the controller's: dashboard (immediate commands and queries), motion
(queued MovL / MovJ / JointMovJ, Sync) and real-time feedback (one 1440-byte packet every 8 ms).
Replies follow the controller's syntax `ErrorID,{values},Name(params);`, including -10000 for an
unknown command, -20000 for a wrong parameter count, -3000N / -4000N for a wrong or out-of-range
parameter N. Motion uses simple kinematics: constant speed along a straight line (MovL and MovJ
alike), speed = max speed x SpeedFactor % x SpeedL %. Ports are ephemeral unless given.

Scripted faults: `inject_error(ids)` (robot mode 9, queue aborted), `refuse(name, error_id)`
(the next reply to `name` carries that ErrorID), `drop_connections()` (every client socket closed,
servers keep listening), `corrupt_feedback(n)` (bad TestValue), `stop()` (the robot is gone).
"""

from __future__ import annotations

import math
import re
import socket
import struct
import threading
import time
from dataclasses import dataclass

PACKET_BYTES = 1440
TEST_VALUE = 0x0123456789ABCDEF
TICK_S = 0.008
IK_ERROR_ID = 22  # the emulator's own code for an unreachable target (not from the vendor's table)

MODE_DISABLED, MODE_ENABLE, MODE_RUNNING, MODE_ERROR = 4, 5, 7, 9
_REQUEST = re.compile(r"^\s*([A-Za-z]\w*)\((.*)\)\s*$", re.S)


@dataclass
class _Move:
    target: tuple[float, float, float, float]
    speed_mm_s: float
    name: str


def joints_for(x: float, y: float, z: float, r: float) -> tuple[float, float, float, float]:
    """Rough MG400-like joint angles (deg): base yaw, a two-link 175 mm / 175 mm arm, wrist."""
    j1 = math.degrees(math.atan2(y, x))
    reach, height = math.hypot(x, y) - 60.0, z + 20.0
    d = min(349.0, max(1.0, math.hypot(reach, height)))
    a = math.degrees(math.acos(min(1.0, d / 350.0)))
    j2 = 90.0 - math.degrees(math.atan2(height, reach)) - a
    j3 = 2.0 * a - 90.0
    return (j1, j2, j3, r - j1)


class MG400Emulator:
    """Run with `with MG400Emulator() as emu:`; `emu.ports` gives the three port numbers."""

    def __init__(self, home: tuple[float, float, float, float] = (300.0, 0.0, 100.0, 0.0),
                 max_linear_speed_mm_s: float = 500.0, pose_values: int = 4,
                 ports: tuple[int, int, int] = (0, 0, 0), host: str = "127.0.0.1"):
        self.host = host
        self.pose = list(home)
        self.max_linear_speed_mm_s = max_linear_speed_mm_s
        self.pose_values = pose_values
        self.mode = MODE_DISABLED
        self.enabled = False
        self.speed_factor = 100
        self.error_ids: list[int] = []
        self.queue: list[_Move] = []
        self.digital_outputs = 0
        self.log: list[str] = []  # every request, in order of arrival
        self.feedback_packets = 0
        self._refusals: dict[str, int] = {}
        self._corrupt = 0
        self._lock = threading.RLock()
        self._idle = threading.Condition(self._lock)
        self._stop = threading.Event()
        self._clients: list[socket.socket] = []
        self._feedback_clients: list[socket.socket] = []
        self._servers = {role: self._listen(port) for role, port in
                         zip(("dashboard", "motion", "feedback"), ports, strict=True)}
        self.ports = {role: s.getsockname()[1] for role, s in self._servers.items()}
        self._threads = [threading.Thread(target=self._accept, args=(role,), daemon=True,
                                          name=f"mg400-{role}") for role in self._servers]
        self._threads.append(threading.Thread(target=self._tick, daemon=True, name="mg400-feedback"))
        for t in self._threads:
            t.start()

    def __enter__(self) -> MG400Emulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _listen(self, port: int) -> socket.socket:
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind((self.host, port))
        s.listen(4)
        s.settimeout(0.05)
        return s

    def stop(self) -> None:
        """The robot is gone: close every socket, listeners included."""
        self._stop.set()
        self.drop_connections()
        for s in self._servers.values():
            s.close()
        for t in self._threads:
            t.join(timeout=2.0)

    # scripted faults
    def inject_error(self, ids: list[int]) -> None:
        with self._lock:
            self.error_ids = list(ids)
            self.mode = MODE_ERROR
            self.queue.clear()
            self._idle.notify_all()

    def refuse(self, name: str, error_id: int) -> None:
        with self._lock:
            self._refusals[name] = error_id

    def corrupt_feedback(self, n: int = 1) -> None:
        with self._lock:
            self._corrupt += n

    def drop_connections(self) -> None:
        with self._lock:
            clients, self._clients, self._feedback_clients = self._clients, [], []
        for c in clients:
            try:
                c.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            c.close()

    # servers
    def _accept(self, role: str) -> None:
        server = self._servers[role]
        while not self._stop.is_set():
            try:
                conn, _ = server.accept()
            except (TimeoutError, OSError):
                continue
            conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            with self._lock:
                self._clients.append(conn)
                if role == "feedback":
                    self._feedback_clients.append(conn)
            if role != "feedback":
                threading.Thread(target=self._serve, args=(role, conn), daemon=True).start()

    def _serve(self, role: str, conn: socket.socket) -> None:
        buf = ""
        while not self._stop.is_set():
            try:
                data = conn.recv(1024)
            except OSError:
                return
            if not data:
                return
            buf += data.decode("ascii", "replace")
            while True:
                end = buf.find(")")
                if end < 0:
                    break
                request, buf = buf[:end + 1], buf[end + 1:].lstrip(";\r\n ")
                reply = self._reply(role, request.strip())
                try:
                    conn.sendall(reply.encode("ascii"))
                except OSError:
                    return

    def _reply(self, role: str, request: str) -> str:
        with self._lock:
            self.log.append(request)
        m = _REQUEST.match(request)
        if not m:
            return f"-10000,{{}},{request};"
        name, raw = m.group(1), m.group(2).strip()
        args = [a.strip() for a in raw.split(",")] if raw else []
        positional = [a for a in args if "=" not in a]
        keywords = dict(a.split("=", 1) for a in args if "=" in a)
        table = self._dashboard if role == "dashboard" else self._motion
        handler = table().get(name)
        if handler is None:
            return f"-10000,{{}},{name}({raw});"
        with self._lock:
            refused = self._refusals.pop(name, None)
        if refused is not None:
            return f"{refused},{{}},{name}({raw});"
        counts, fn = handler
        if len(positional) not in counts:
            return f"-20000,{{}},{name}({raw});"
        numbers = []
        for i, a in enumerate(positional, start=1):
            try:
                numbers.append(float(a))
            except ValueError:
                return f"-{30000 + i},{{}},{name}({raw});"
        err, values = fn(numbers, keywords)
        return f"{err},{{{values}}},{name}({raw});"

    def _dashboard(self) -> dict:
        return {
            "EnableRobot": ((0, 1), self._enable), "DisableRobot": ((0,), self._disable),
            "ClearError": ((0,), self._clear_error), "ResetRobot": ((0,), self._reset),
            "SpeedFactor": ((1,), self._speed_factor), "RobotMode": ((0,), lambda a, k: (0, str(self.mode))),
            "GetErrorID": ((0,), self._get_error_id), "GetPose": ((0,), self._get_pose),
            "GetAngle": ((0,), self._get_angle), "DO": ((2,), self._do),
        }

    def _motion(self) -> dict:
        return {"MovL": ((4,), self._queue_move("MovL", "SpeedL")),
                "MovJ": ((4,), self._queue_move("MovJ", "SpeedJ")),
                "JointMovJ": ((4,), self._joint_move), "Sync": ((0,), self._sync)}

    def _enable(self, args: list[float], kw: dict) -> tuple[int, str]:
        if args and not 0.0 <= args[0] <= 0.5:
            return -40001, ""
        with self._lock:
            self.enabled = True
            if self.mode != MODE_ERROR:
                self.mode = MODE_ENABLE
        return 0, ""

    def _disable(self, args: list[float], kw: dict) -> tuple[int, str]:
        with self._lock:
            self.enabled = False
            self.queue.clear()
            if self.mode != MODE_ERROR:
                self.mode = MODE_DISABLED
            self._idle.notify_all()
        return 0, ""

    def _clear_error(self, args: list[float], kw: dict) -> tuple[int, str]:
        with self._lock:
            self.error_ids = []
            if self.mode == MODE_ERROR:
                self.mode = MODE_ENABLE if self.enabled else MODE_DISABLED
        return 0, ""

    def _reset(self, args: list[float], kw: dict) -> tuple[int, str]:
        with self._lock:
            self.queue.clear()
            if self.mode == MODE_RUNNING:
                self.mode = MODE_ENABLE
            self._idle.notify_all()
        return 0, ""

    def _speed_factor(self, args: list[float], kw: dict) -> tuple[int, str]:
        if not 1 <= args[0] <= 100:
            return -40001, ""
        self.speed_factor = int(args[0])
        return 0, ""

    def _get_error_id(self, args: list[float], kw: dict) -> tuple[int, str]:
        ids = ",".join(str(i) for i in self.error_ids)
        return 0, f"[[{ids}],[],[],[],[]]"

    def _get_pose(self, args: list[float], kw: dict) -> tuple[int, str]:
        with self._lock:
            values = [*self.pose, 0.0, 0.0][:self.pose_values]
        return 0, ",".join(f"{v:.6f}" for v in values)

    def _get_angle(self, args: list[float], kw: dict) -> tuple[int, str]:
        with self._lock:
            values = [*joints_for(*self.pose), 0.0, 0.0][:self.pose_values]
        return 0, ",".join(f"{v:.6f}" for v in values)

    def _do(self, args: list[float], kw: dict) -> tuple[int, str]:
        index, status = int(args[0]), int(args[1])
        if not 1 <= index <= 16:
            return -40001, ""
        if status not in (0, 1):
            return -40002, ""
        with self._lock:
            bit = 1 << (index - 1)
            self.digital_outputs = (self.digital_outputs | bit) if status else (self.digital_outputs & ~bit)
        return 0, ""

    def _queue_move(self, name: str, speed_key: str):
        def handler(args: list[float], kw: dict) -> tuple[int, str]:
            pct = float(kw.get(speed_key, 100))
            if not 1 <= pct <= 100:
                return -40005, ""
            with self._lock:
                if not self.enabled or self.mode in (MODE_ERROR, MODE_DISABLED):
                    return -1, ""
                speed = self.max_linear_speed_mm_s * self.speed_factor / 100.0 * pct / 100.0
                self.queue.append(_Move((args[0], args[1], args[2], args[3]), speed, name))
            return 0, ""
        return handler

    def _joint_move(self, args: list[float], kw: dict) -> tuple[int, str]:
        return -10000, ""  # not emulated: the driver never sends it

    def _sync(self, args: list[float], kw: dict) -> tuple[int, str]:
        with self._lock:
            self._idle.wait_for(lambda: not self.queue or self._stop.is_set(), timeout=30.0)
        return 0, ""  # like the controller: 0 even when an alarm aborted the queue (docs/hardware.md §5)

    @staticmethod
    def reachable(target: tuple[float, float, float, float]) -> bool:
        radius = math.hypot(target[0], target[1])
        return 120.0 <= radius <= 440.0 and -150.0 <= target[2] <= 200.0

    # motion and feedback
    def _advance(self, dt_s: float) -> None:
        with self._lock:
            if self.mode == MODE_ERROR or not self.queue:
                if self.mode == MODE_RUNNING:
                    self.mode = MODE_ENABLE
                self._idle.notify_all()
                return
            move = self.queue[0]
            if not self.reachable(move.target):
                self.inject_error([IK_ERROR_ID])
                return
            self.mode = MODE_RUNNING
            d = [t - p for t, p in zip(move.target, self.pose, strict=True)]
            dist = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2) or abs(d[3])
            step = move.speed_mm_s * dt_s
            if dist <= step:
                self.pose = list(move.target)
                self.queue.pop(0)
                if not self.queue:
                    self.mode = MODE_ENABLE
                    self._idle.notify_all()
            else:
                self.pose = [p + di * step / dist for p, di in zip(self.pose, d, strict=True)]

    def packet(self) -> bytes:
        """The current 1440-byte real-time feedback packet (little-endian, docs/hardware.md §3)."""
        buf = bytearray(PACKET_BYTES)
        with self._lock:
            struct.pack_into("<H", buf, 0, PACKET_BYTES)
            struct.pack_into("<Q", buf, 16, self.digital_outputs)
            struct.pack_into("<Q", buf, 24, self.mode)
            struct.pack_into("<Q", buf, 32, int(time.time() * 1000))
            test_value = TEST_VALUE
            if self._corrupt:
                self._corrupt -= 1
                test_value = 0xDEADBEEF
            struct.pack_into("<Q", buf, 48, test_value)
            struct.pack_into("<d", buf, 64, self.speed_factor / 100.0)
            struct.pack_into("<6d", buf, 432, *joints_for(*self.pose), 0.0, 0.0)
            struct.pack_into("<6d", buf, 624, *self.pose, 0.0, 0.0)
            buf[1026] = int(self.enabled)
            buf[1029] = int(self.mode == MODE_ERROR)
            buf[1031] = 1
        return bytes(buf)

    def _tick(self) -> None:
        next_t = time.monotonic()
        while not self._stop.is_set():
            self._advance(TICK_S)
            data = self.packet()
            with self._lock:
                clients = list(self._feedback_clients)
                self.feedback_packets += 1
            for c in clients:
                try:
                    c.sendall(data)
                except OSError:
                    with self._lock:
                        if c in self._feedback_clients:
                            self._feedback_clients.remove(c)
            next_t += TICK_S
            self._stop.wait(max(0.0, next_t - time.monotonic()))
