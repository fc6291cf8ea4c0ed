"""A Dynamixel Protocol 2.0 bus emulator on a pseudo-terminal (tests and `vfgrasp bench hand`).

The unmodified dynamixel-sdk opens the pty's slave side as its serial port; a thread on the master
side parses instruction packets (header, length, byte stuffing, CRC-16/0x8005), answers from a
per-servo XM430-like control table (docs/hardware.md §2) and applies PING, READ, WRITE, REBOOT, SYNC
READ and SYNC WRITE, including indirect addressing. Replies are event-driven: each is written the
moment its instruction is parsed. Servo physics move only on `step()` (one control cycle), or once
per SYNC READ when `auto_step` is on, so tests never depend on wall-clock time.

Scripted faults: `drop(id, n)` (no reply: the SDK times out), `corrupt(id, n)` (a reply with a
bad CRC), `alert(id, bits)` (hardware error status; torque shuts down until REBOOT), temperature
and obstacles (a finger blocked at a position, pushing with its goal current).

Every write that reaches Current Limit, Goal Current or Torque Enable is logged per servo
(`Servo.current_log`), so a test can replay the current a servo held over a whole run
(`Servo.held_currents`).
"""

from __future__ import annotations

import os
import select
import threading
import tty
from collections.abc import Callable
from dataclasses import dataclass, field

HEADER = b"\xff\xff\xfd\x00"
BROADCAST_ID = 0xFE

INST_PING, INST_READ, INST_WRITE, INST_REBOOT = 0x01, 0x02, 0x03, 0x08
INST_STATUS, INST_SYNC_READ, INST_SYNC_WRITE = 0x55, 0x82, 0x83

ERR_INSTRUCTION, ERR_CRC, ERR_DATA_RANGE, ERR_DATA_LENGTH, ERR_ACCESS = 2, 3, 4, 5, 7
ERRBIT_ALERT = 0x80

# XM430 control table addresses (docs/hardware.md §2)
MODEL_NUMBER, FIRMWARE_VERSION, ID, BAUD_RATE, RETURN_DELAY = 0, 6, 7, 8, 9
OPERATING_MODE, CURRENT_LIMIT, MAX_POSITION, MIN_POSITION = 11, 38, 48, 52
TORQUE_ENABLE, LED, HARDWARE_ERROR = 64, 65, 70
GOAL_CURRENT, GOAL_VELOCITY, PROFILE_VELOCITY, GOAL_POSITION = 102, 104, 112, 116
MOVING, PRESENT_CURRENT, PRESENT_VELOCITY, PRESENT_POSITION = 122, 126, 128, 132
PRESENT_VOLTAGE, PRESENT_TEMPERATURE = 144, 146
INDIRECT_ADDRESS, INDIRECT_DATA, INDIRECT_COUNT = 168, 224, 28
TABLE_SIZE = 700
RAM_START = 64


def _crc_table() -> list[int]:
    table = []
    for i in range(256):
        crc = i << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) if crc & 0x8000 else (crc << 1)
        table.append(crc & 0xFFFF)
    return table


_CRC_TABLE = _crc_table()


def crc16(data: bytes) -> int:
    """CRC-16 of Protocol 2.0: polynomial 0x8005, init 0, no reflection, no final XOR."""
    crc = 0
    for b in data:
        crc = ((crc << 8) ^ _CRC_TABLE[((crc >> 8) ^ b) & 0xFF]) & 0xFFFF
    return crc


def stuff(body: bytes) -> bytes:
    """Insert an extra 0xFD after every FF FF FD inside INST..PARAMS."""
    out = bytearray()
    for b in body:
        out.append(b)
        if b == 0xFD and len(out) >= 3 and out[-3] == 0xFF and out[-2] == 0xFF:
            out.append(0xFD)
    return bytes(out)


def unstuff(body: bytes) -> bytes:
    """Remove the extra 0xFD after each FF FF FD (the correct inverse of `stuff`)."""
    out = bytearray()
    i = 0
    while i < len(body):
        out.append(body[i])
        if body[i] == 0xFD and len(out) >= 3 and out[-3] == 0xFF and out[-2] == 0xFF \
                and i + 1 < len(body) and body[i + 1] == 0xFD:
            i += 1
        i += 1
    return bytes(out)


def packet(servo_id: int, body: bytes) -> bytes:
    """A whole packet: header, id, length, stuffed body (INST.. PARAMS), CRC."""
    stuffed = stuff(body)
    head = HEADER + bytes([servo_id]) + (len(stuffed) + 2).to_bytes(2, "little")
    msg = head + stuffed
    return msg + crc16(msg).to_bytes(2, "little")


@dataclass(frozen=True)
class RegisterWrite:
    """A write that reached Current Limit, Goal Current or Torque Enable: the register and its value
    as stored (a Goal Current above the Current Limit is stored clamped)."""

    register: int
    value: int


CURRENT_REGISTERS = (CURRENT_LIMIT, GOAL_CURRENT, TORQUE_ENABLE)


@dataclass
class Servo:
    """One emulated servo: a control table plus a first-order model of the finger."""

    servo_id: int
    model_number: int = 1020          # XM430-W350
    firmware: int = 48
    speed_counts_per_step: int = 40   # free motion per control cycle
    contact_gain_lsb_per_count: float = 2.0
    obstacle_counts: int | None = None  # position at which the finger meets the object
    table: bytearray = field(default_factory=lambda: bytearray(TABLE_SIZE))
    received: list[int] = field(default_factory=list)  # instruction codes addressed to it
    current_log: list[RegisterWrite] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.reset_eeprom()
        self.reset_ram(present_position=2048)
        self.power_on = (self.get(CURRENT_LIMIT, 2), self.get(GOAL_CURRENT, 2))

    def held_currents(self) -> list[int]:
        """The current cap (LSB) the servo held with torque on after each logged write, replayed
        from power-on: the Goal Current in current-based position mode, else the Current Limit."""
        limit, goal = self.power_on
        torque = False
        held = []
        for w in self.current_log:
            if w.register == CURRENT_LIMIT:
                limit = w.value
                goal = min(goal, limit)
            elif w.register == GOAL_CURRENT:
                goal = w.value
            else:
                torque = bool(w.value)
            if torque:
                held.append(min(goal, limit) if self.table[OPERATING_MODE] == 5 else limit)
        return held

    def reset_eeprom(self) -> None:
        self.put(MODEL_NUMBER, 2, self.model_number)
        self.put(FIRMWARE_VERSION, 1, self.firmware)
        self.put(ID, 1, self.servo_id)
        self.put(BAUD_RATE, 1, 1)
        self.put(RETURN_DELAY, 1, 250)
        self.put(OPERATING_MODE, 1, 3)
        self.put(CURRENT_LIMIT, 2, 1193)
        self.put(MAX_POSITION, 4, 4095)
        self.put(MIN_POSITION, 4, 0)

    def reset_ram(self, present_position: int) -> None:
        """Power-on RAM: torque off, goals at the present position, default indirect map."""
        self.table[RAM_START:] = bytes(TABLE_SIZE - RAM_START)
        self.put(PRESENT_POSITION, 4, present_position)
        self.put(GOAL_POSITION, 4, present_position)
        self.put(GOAL_CURRENT, 2, self.get(CURRENT_LIMIT, 2))
        self.put(PRESENT_VOLTAGE, 2, 120)
        self.put(PRESENT_TEMPERATURE, 1, 30)
        for n in range(INDIRECT_COUNT):
            self.put(INDIRECT_ADDRESS + 2 * n, 2, INDIRECT_DATA + n)

    def get(self, addr: int, size: int, signed: bool = False) -> int:
        return int.from_bytes(self.table[addr:addr + size], "little", signed=signed)

    def put(self, addr: int, size: int, value: int) -> None:
        self.table[addr:addr + size] = (value & ((1 << (8 * size)) - 1)).to_bytes(size, "little")

    def _map(self, addr: int) -> int:
        if INDIRECT_DATA <= addr < INDIRECT_DATA + INDIRECT_COUNT:
            return self.get(INDIRECT_ADDRESS + 2 * (addr - INDIRECT_DATA), 2)
        return addr

    def read_bytes(self, addr: int, length: int) -> bytes:
        return bytes(self.table[self._map(a)] for a in range(addr, addr + length))

    def write_bytes(self, addr: int, data: bytes) -> int:
        """Apply a WRITE; returns the status error code (0 ok)."""
        if addr + len(data) > TABLE_SIZE:
            return ERR_DATA_RANGE
        targets = [self._map(addr + i) for i in range(len(data))]
        if any(t < RAM_START for t in targets) and self.torque_on:
            return ERR_ACCESS  # EEPROM is writable only with torque off
        if TORQUE_ENABLE in targets and self.hardware_error and data[targets.index(TORQUE_ENABLE)]:
            return ERR_ACCESS  # after a shutdown only REBOOT re-enables torque
        if OPERATING_MODE in targets and data[targets.index(OPERATING_MODE)] not in (0, 1, 3, 4, 5, 16):
            return ERR_DATA_RANGE
        for t, b in zip(targets, data, strict=True):
            self.table[t] = b
        if GOAL_CURRENT in targets:
            limit = self.get(CURRENT_LIMIT, 2)
            goal = self.get(GOAL_CURRENT, 2, signed=True)
            if abs(goal) > limit:
                self.put(GOAL_CURRENT, 2, max(-limit, min(limit, goal)))
        for register in CURRENT_REGISTERS:
            if register in targets:
                size = 1 if register == TORQUE_ENABLE else 2
                self.current_log.append(RegisterWrite(register, self.get(register, size)))
        return 0

    @property
    def torque_on(self) -> bool:
        return bool(self.table[TORQUE_ENABLE])

    @property
    def hardware_error(self) -> int:
        return self.table[HARDWARE_ERROR]

    @property
    def position(self) -> int:
        return self.get(PRESENT_POSITION, 4, signed=True)

    @property
    def goal_position(self) -> int:
        return self.get(GOAL_POSITION, 4, signed=True)

    @property
    def goal_current(self) -> int:
        return self.get(GOAL_CURRENT, 2, signed=True)

    def status_error(self, code: int = 0) -> int:
        return code | (ERRBIT_ALERT if self.hardware_error else 0)

    def step(self) -> None:
        """One control cycle: move toward the goal; an obstacle stops the finger and loads it."""
        pos = self.position
        if not self.torque_on:
            self.put(MOVING, 1, 0)
            self.put(PRESENT_CURRENT, 2, 0)
            return
        goal = max(self.get(MIN_POSITION, 4), min(self.get(MAX_POSITION, 4), self.goal_position))
        delta = max(-self.speed_counts_per_step, min(self.speed_counts_per_step, goal - pos))
        new = pos + delta
        current = 8 * (1 if delta > 0 else -1 if delta < 0 else 0)
        limit = abs(self.goal_current) if self.table[OPERATING_MODE] == 5 else self.get(CURRENT_LIMIT, 2)
        if self.obstacle_counts is not None and goal > self.obstacle_counts and new >= self.obstacle_counts:
            new = min(max(pos, self.obstacle_counts), new)
            current = int(min(limit, self.contact_gain_lsb_per_count * (goal - new)))
        self.put(PRESENT_POSITION, 4, new)
        self.put(PRESENT_VELOCITY, 4, new - pos)
        self.put(MOVING, 1, int(new != pos))
        self.put(PRESENT_CURRENT, 2, current)

    def alert(self, bits: int) -> None:
        """Raise hardware error status bits (e.g. 1 << 5 overload): torque shuts down."""
        self.table[HARDWARE_ERROR] |= bits
        self.table[TORQUE_ENABLE] = 0
        self.current_log.append(RegisterWrite(TORQUE_ENABLE, 0))

    def reboot(self) -> None:
        self.reset_ram(present_position=self.position)
        self.current_log += [RegisterWrite(TORQUE_ENABLE, 0), RegisterWrite(GOAL_CURRENT, self.goal_current)]


@dataclass
class _Script:
    drop: int = 0
    corrupt: int = 0


class DynamixelEmulator:
    """Servos on one pseudo-terminal bus; `port` is the device path to give the SDK."""

    def __init__(self, servos: list[Servo] | None = None, auto_step: bool = False):
        self.servos: dict[int, Servo] = {s.servo_id: s for s in (servos or [Servo(1), Servo(2)])}
        self.auto_step = auto_step
        self.lock = threading.RLock()
        self._handled = threading.Condition(self.lock)
        self.packets_in = 0
        self.crc_errors_in = 0
        self.sync_writes = 0
        self.sync_reads = 0
        self._scripts: dict[int, _Script] = {}
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        tty.setraw(self._master)
        self.port = os.ttyname(self._slave)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="dynamixel-emulator", daemon=True)
        self._thread.start()

    def __enter__(self) -> DynamixelEmulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self._stop.is_set():
            return
        self._stop.set()
        self._thread.join(timeout=2.0)
        for fd in (self._master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass

    def wait_until(self, predicate: Callable[[], bool], timeout_s: float = 5.0) -> bool:
        """Wait (re-checking after every handled packet) until `predicate()` holds.

        Instructions without a reply (SYNC WRITE) are applied asynchronously: tests wait on the
        control table rather than sleeping.
        """
        with self.lock:
            return self._handled.wait_for(predicate, timeout=timeout_s)

    def step(self, n: int = 1) -> None:
        """Advance every servo by `n` control cycles."""
        with self.lock:
            for _ in range(n):
                for s in self.servos.values():
                    s.step()

    def drop(self, servo_id: int, n: int = 1) -> None:
        """Do not answer the next `n` instructions addressed to `servo_id`."""
        with self.lock:
            self._scripts.setdefault(servo_id, _Script()).drop += n

    def corrupt(self, servo_id: int, n: int = 1) -> None:
        """Answer the next `n` instructions to `servo_id` with a bad CRC."""
        with self.lock:
            self._scripts.setdefault(servo_id, _Script()).corrupt += n

    def _serve(self) -> None:
        buf = bytearray()
        while not self._stop.is_set():
            ready, _, _ = select.select([self._master], [], [], 0.05)
            if not ready:
                continue
            try:
                chunk = os.read(self._master, 4096)
            except OSError:
                return
            buf.extend(chunk)
            while True:
                pkt = self._take_packet(buf)
                if pkt is None:
                    break
                servo_id, body = pkt
                with self.lock:
                    reply = self._handle(servo_id, body)
                if reply:
                    os.write(self._master, reply)
                with self.lock:
                    self._handled.notify_all()

    def _take_packet(self, buf: bytearray) -> tuple[int, bytes] | None:
        """Cut the next whole instruction packet from `buf` (None until one is complete)."""
        while True:
            start = buf.find(HEADER)
            if start < 0:
                del buf[:max(0, len(buf) - 3)]
                return None
            del buf[:start]
            if len(buf) < 7:
                return None
            length = int.from_bytes(buf[5:7], "little")
            if len(buf) < 7 + length:
                return None
            raw = bytes(buf[:7 + length])
            del buf[:7 + length]
            if crc16(raw[:-2]) != int.from_bytes(raw[-2:], "little"):
                self.crc_errors_in += 1
                servo = self.servos.get(raw[4])
                if servo is not None:  # a servo answers a bad packet with a CRC error status
                    return raw[4], bytes([0xFF, ERR_CRC])
                continue
            self.packets_in += 1
            return raw[4], unstuff(raw[7:-2])

    def _status(self, servo: Servo, error: int, params: bytes = b"") -> bytes:
        script = self._scripts.get(servo.servo_id)
        if script and script.drop:
            script.drop -= 1
            return b""
        out = packet(servo.servo_id, bytes([INST_STATUS, servo.status_error(error)]) + params)
        if script and script.corrupt:
            script.corrupt -= 1
            out = out[:-2] + bytes([out[-2] ^ 0x5A, out[-1]])
        return out

    def _handle(self, servo_id: int, body: bytes) -> bytes:
        inst, params = body[0], body[1:]
        if inst == 0xFF:  # marker from _take_packet: the instruction had a bad CRC
            return self._status(self.servos[servo_id], params[0])
        if inst == INST_SYNC_WRITE and servo_id == BROADCAST_ID:
            self.sync_writes += 1
            addr, size = int.from_bytes(params[0:2], "little"), int.from_bytes(params[2:4], "little")
            rest = params[4:]
            for i in range(0, len(rest) - size + 1, size + 1):
                servo = self.servos.get(rest[i])
                if servo is not None:
                    servo.received.append(inst)
                    servo.write_bytes(addr, rest[i + 1:i + 1 + size])
            return b""
        if inst == INST_SYNC_READ and servo_id == BROADCAST_ID:
            self.sync_reads += 1
            if self.auto_step:
                self.step()
            addr, size = int.from_bytes(params[0:2], "little"), int.from_bytes(params[2:4], "little")
            out = b""
            for sid in params[4:]:
                servo = self.servos.get(sid)
                if servo is not None:
                    servo.received.append(inst)
                    out += self._status(servo, 0, servo.read_bytes(addr, size))
            return out
        if servo_id == BROADCAST_ID and inst == INST_PING:
            return b"".join(self._ping(s) for s in self.servos.values())
        servo = self.servos.get(servo_id)
        if servo is None:
            return b""
        servo.received.append(inst)
        if inst == INST_PING:
            return self._ping(servo)
        if inst == INST_READ:
            if len(params) != 4:
                return self._status(servo, ERR_DATA_LENGTH)
            addr, size = int.from_bytes(params[0:2], "little"), int.from_bytes(params[2:4], "little")
            if addr + size > TABLE_SIZE:
                return self._status(servo, ERR_DATA_RANGE)
            return self._status(servo, 0, servo.read_bytes(addr, size))
        if inst == INST_WRITE:
            if len(params) < 3:
                return self._status(servo, ERR_DATA_LENGTH)
            code = servo.write_bytes(int.from_bytes(params[0:2], "little"), params[2:])
            return self._status(servo, code)
        if inst == INST_REBOOT:
            reply = self._status(servo, 0)
            servo.reboot()
            return reply
        return self._status(servo, ERR_INSTRUCTION)

    def _ping(self, servo: Servo) -> bytes:
        return self._status(servo, 0, servo.model_number.to_bytes(2, "little") + bytes([servo.firmware]))
