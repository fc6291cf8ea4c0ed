"""The Yale OpenHand T-42 on two Dynamixel servos, Protocol 2.0, through dynamixel-sdk.

Setup pings each servo and checks its model, then (torque off) writes Return Delay Time, the
operating mode (current-based position by default), the Current Limit and an indirect-address map
so that ONE sync read of 9 bytes per servo returns hardware error status, moving, present current,
present position and temperature; the Goal Current goes below the Current Limit and torque goes
on last. The Current Limit is the lower of the cell config's and a cap set before connecting
(`cap_current_ma`: the recipe's limit), so the servo itself never holds more, from torque on.
Each control cycle is then one sync read (`state`) and one sync write of both goal positions
(`flush`). The protocol layer (control table, error codes, servo models, the SDK's packet handler)
is `drivers.dynamixel_protocol`. Facts: docs/hardware.md §1, §2, §5.

Timeouts and corrupt status packets are retried a bounded number of times and counted
(`retry_count`); a hardware error alert becomes a `DeviceFault` naming the servo and the bit.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from drivers.dynamixel_config import DynamixelHandSettings, FingerCalibration, ServoInfo
from drivers.dynamixel_protocol import (
    ADDR_CURRENT_LIMIT,
    ADDR_FIRMWARE,
    ADDR_GOAL_CURRENT,
    ADDR_GOAL_POSITION,
    ADDR_HARDWARE_ERROR,
    ADDR_INDIRECT_ADDRESS,
    ADDR_INDIRECT_DATA,
    ADDR_MODEL_NUMBER,
    ADDR_OPERATING_MODE,
    ADDR_PRESENT_TEMPERATURE,
    ADDR_PRESENT_VOLTAGE,
    ADDR_PROFILE_VELOCITY,
    ADDR_RETURN_DELAY,
    ADDR_TORQUE_ENABLE,
    ERRBIT_ALERT,
    KNOWN_OTHER_MODELS,
    MODE_NAMES,
    MODEL_BY_NUMBER,
    MODELS,
    OPERATING_MODES,
    STATE_BYTES,
    STATE_LAYOUT,
    STATUS_ERRORS,
    decode_hardware_error,
    import_sdk,
    make_packet_handler,
    signed,
)
from drivers.protocols import Clock
from vfgrasp_bt.core.errors import ConnectionLost, DeviceError, DeviceFault, DeviceTimeout
from vfgrasp_bt.core.types import FINGERS, FingerState, HandState

log = logging.getLogger(__name__)

DRAIN_MS = 50.0
"""After a retried transaction, bytes arriving this long are a timed-out try's late reply: dropped."""


@dataclass
class _Reading:
    hardware_error: int = 0
    moving: int = 0
    current: int = 0
    position: int = 0
    temperature: int = 0


class DynamixelHand:
    """Two-finger T-42 hand; one sync read per `state()`, one sync write per `flush()`."""

    def __init__(self, settings: DynamixelHandSettings, clock: Clock | None = None):
        self.settings = settings
        self.fingers: tuple[str, ...] = tuple(f for f in FINGERS if f in settings.fingers)
        self.clock = clock
        self.model = MODELS[settings.model]
        self.retry_count = 0
        self.cycles = 0
        self._sdk: Any = None
        self._port: Any = None
        self._ph: Any = None
        self._sync_read: Any = None
        self._targets: dict[str, int] = {}
        self._last: dict[str, _Reading] = {}
        self._hot: set[str] = set()
        self._torque_wanted = False
        self._torque_on = False
        self._cap_ma = settings.current_limit_ma
        self._goal_ma = settings.default_current_ma

    def _device(self, finger: str | None = None) -> str:
        if finger is None:
            return f"{self.settings.name} (Dynamixel bus {self.settings.port})"
        return f"{self.settings.name}/{finger} (Dynamixel id {self.settings.fingers[finger].servo_id})"

    def _open_port(self) -> None:
        if self._port is not None:
            return
        sdk = self._sdk = import_sdk()
        port = sdk.PortHandler(self.settings.port)
        try:
            port.openPort()
        except Exception as e:  # noqa: BLE001 - pyserial raises SerialException / OSError
            raise ConnectionLost(self._device(), f"cannot open the serial port: {e}") from None
        if not port.setBaudRate(self.settings.baud):
            port.closePort()
            raise ConnectionLost(self._device(), f"baud rate {self.settings.baud} is not supported")
        self._port, self._ph = port, make_packet_handler(sdk)

    def connect(self) -> None:
        self._open_port()
        for finger in self.fingers:
            self._check_model(finger)
            self._configure(finger)
        sdk = self._sdk
        self._sync_read = sdk.GroupSyncRead(self._port, self._ph, ADDR_INDIRECT_DATA, STATE_BYTES)
        for finger in self.fingers:
            self._sync_read.addParam(self.settings.fingers[finger].servo_id)
        self.state()
        self._targets = {f: self._last[f].position for f in self.fingers}
        self.set_current_limit_ma(self.settings.default_current_ma)
        self._sync_write(ADDR_TORQUE_ENABLE, 1, {f: 1 for f in self.fingers})
        self._torque_on = self._torque_wanted = True

    def close(self) -> None:
        if self._port is not None:
            self._port.closePort()
        self._port = self._sync_read = None

    def _txrx(self, finger: str | None, what: str, call: Callable[[], tuple[Any, ...]],
              alert_ok: bool = False) -> Any:
        """Run one SDK transaction with bounded retries; returns its value (or None)."""
        sdk = self._sdk
        attempts = self.settings.retries + 1
        for attempt in range(attempts):
            out = call()
            value, result, error = (out if len(out) == 3 else (None, *out))
            if result == sdk.COMM_SUCCESS:
                if attempt > 0:
                    # the timed-out try's reply may still come: the next transaction would take it
                    # for its own (a write's status packet read back as a register value)
                    self._drain_late_replies()
                if error & 0x7F:
                    raise DeviceFault(self._device(finger), f"{what}: status error: "
                                      f"{STATUS_ERRORS.get(error & 0x7F, f'code {error & 0x7F}')}")
                if error & ERRBIT_ALERT and not alert_ok:
                    raise self._alert_error(finger)
                return value
            if result not in (sdk.COMM_RX_TIMEOUT, sdk.COMM_RX_CORRUPT) or attempt == attempts - 1:
                raise self._comm_error(finger, what, result, attempts)
            self.retry_count += 1
            log.warning("%s: %s: %s, retrying (%d so far)", self._device(finger), what,
                        self._ph.getTxRxResult(result), self.retry_count)
        raise AssertionError("unreachable")

    def _drain_late_replies(self, window_ms: float = DRAIN_MS) -> None:
        """Read and drop whatever arrives on the bus within `window_ms` (the SDK's own port timer)."""
        port = self._port
        if port is None:
            return
        port.setPacketTimeoutMillis(window_ms)
        dropped = 0
        while not port.isPacketTimeout():
            dropped += len(port.readPort(64) or b"")
        port.clearPort()
        if dropped:
            log.warning("%s: dropped %d byte(s) of a late status packet after a retry", self.settings.port, dropped)

    def _comm_error(self, finger: str | None, what: str, result: int, attempts: int) -> DeviceError:
        sdk = self._sdk
        if result == sdk.COMM_RX_TIMEOUT:
            return DeviceTimeout(self._device(finger), f"{what}: no status packet after {attempts} tries "
                                 "(check power, cable, id and baud rate)")
        if result == sdk.COMM_RX_CORRUPT:
            return DeviceFault(self._device(finger), f"{what}: corrupt status packet after {attempts} tries "
                               "(CRC or length mismatch: check the cable and termination)")
        return ConnectionLost(self._device(finger), f"{what}: {self._ph.getTxRxResult(result)}")

    def _alert_error(self, finger: str | None) -> DeviceFault:
        bits = 0
        if finger is not None:
            sid = self.settings.fingers[finger].servo_id
            bits = self._txrx(finger, "read hardware error status",
                              lambda: self._ph.read1ByteTxRx(self._port, sid, ADDR_HARDWARE_ERROR),
                              alert_ok=True)
        what = decode_hardware_error(bits) if bits else "unknown cause"
        return DeviceFault(self._device(finger), f"hardware error alert: {what}; torque is off until "
                           "reboot")

    def _write(self, finger: str, addr: int, size: int, value: int, what: str, alert_ok: bool = False) -> None:
        sid = self.settings.fingers[finger].servo_id
        fn = {1: self._ph.write1ByteTxRx, 2: self._ph.write2ByteTxRx, 4: self._ph.write4ByteTxRx}[size]
        self._txrx(finger, what, lambda: fn(self._port, sid, addr, value & ((1 << (8 * size)) - 1)),
                   alert_ok=alert_ok)

    def _read(self, finger: str, addr: int, size: int, what: str) -> int:
        sid = self.settings.fingers[finger].servo_id
        fn = {1: self._ph.read1ByteTxRx, 2: self._ph.read2ByteTxRx, 4: self._ph.read4ByteTxRx}[size]
        return int(self._txrx(finger, what, lambda: fn(self._port, sid, addr), alert_ok=True))

    def _ping(self, finger: str) -> tuple[int, int]:
        """(model number, firmware); ping() raises IndexError on a data-less error status (docs/hardware.md §5)."""
        sid = self.settings.fingers[finger].servo_id

        def call() -> tuple[Any, ...]:
            try:
                return self._ph.ping(self._port, sid)
            except IndexError:
                return 0, self._sdk.COMM_SUCCESS, 0
        model = self._txrx(finger, "ping", call, alert_ok=True)
        firmware = self._read(finger, ADDR_FIRMWARE, 1, "read firmware version")
        return int(model or self._read(finger, ADDR_MODEL_NUMBER, 2, "read model number")), firmware

    def _check_model(self, finger: str) -> None:
        number, _ = self._ping(finger)
        if number != self.model.number:
            found = MODEL_BY_NUMBER[number].name if number in MODEL_BY_NUMBER else \
                KNOWN_OTHER_MODELS.get(number, "unknown model")
            raise DeviceFault(self._device(finger), f"model number {number} ({found}) found, the cell "
                              f"config says {self.model.name} ({self.model.number})")

    def _configure(self, finger: str) -> None:
        s = self.settings
        self._write(finger, ADDR_TORQUE_ENABLE, 1, 0, "torque off for setup", alert_ok=True)
        self._write(finger, ADDR_RETURN_DELAY, 1, s.return_delay_us // 2, "write Return Delay Time")
        self._write(finger, ADDR_OPERATING_MODE, 1, OPERATING_MODES[s.operating_mode], "write Operating Mode")
        self._write(finger, ADDR_CURRENT_LIMIT, 2, self._current_lsb(self._cap_ma), "write Current Limit")
        n = 0
        for _, addr, size in STATE_LAYOUT:
            for k in range(size):
                self._write(finger, ADDR_INDIRECT_ADDRESS + 2 * n, 2, addr + k, "write indirect address")
                n += 1
        self._write(finger, ADDR_PROFILE_VELOCITY, 4, s.profile_velocity, "write Profile Velocity")
        bits = self._read(finger, ADDR_HARDWARE_ERROR, 1, "read hardware error status")
        if bits:
            raise DeviceFault(self._device(finger), f"hardware error alert: {decode_hardware_error(bits)}; "
                              "reboot the servo (DynamixelHand.reboot)")

    def _current_lsb(self, current_ma: float) -> int:
        """Register units for a current, rounded down: a limit is never exceeded by rounding."""
        lsb = math.floor(current_ma / self.model.current_ma_per_lsb + 1e-9)
        return max(0, min(self.model.max_current_lsb, lsb))

    def _sync_write(self, addr: int, size: int, values: Mapping[str, int]) -> None:
        gsw = self._sdk.GroupSyncWrite(self._port, self._ph, addr, size)
        for finger, value in values.items():
            v = value & ((1 << (8 * size)) - 1)
            gsw.addParam(self.settings.fingers[finger].servo_id, list(v.to_bytes(size, "little")))
        result = gsw.txPacket()
        if result != self._sdk.COMM_SUCCESS:
            raise ConnectionLost(self._device(), f"sync write: {self._ph.getTxRxResult(result)}")

    def _sync_read_once(self) -> dict[str, _Reading]:
        """One sync read with retries; names the first servo that did not answer."""
        sdk, gsr = self._sdk, self._sync_read
        if gsr is None:
            raise DeviceError(self._device(), "state() before connect()")
        attempts = self.settings.retries + 1
        for attempt in range(attempts):
            result = gsr.txRxPacket()
            if result == sdk.COMM_SUCCESS:
                break
            failed = next((f for f in self.fingers
                           if len(gsr.data_dict.get(self.settings.fingers[f].servo_id, [])) < STATE_BYTES),
                          None)
            if result not in (sdk.COMM_RX_TIMEOUT, sdk.COMM_RX_CORRUPT) or attempt == attempts - 1:
                raise self._comm_error(failed, "sync read", result, attempts)
            self.retry_count += 1
            log.warning("%s: sync read: %s, retrying (%d so far)", self._device(failed),
                        self._ph.getTxRxResult(result), self.retry_count)
        readings = {}
        for finger in self.fingers:
            sid = self.settings.fingers[finger].servo_id
            r, offset = _Reading(), 0
            for name, _, size in STATE_LAYOUT:
                setattr(r, name, signed(gsr.getData(sid, ADDR_INDIRECT_DATA + offset, size), size)
                        if name in ("current", "position") else gsr.getData(sid, ADDR_INDIRECT_DATA + offset, size))
                offset += size
            readings[finger] = r
        self._last = readings
        return readings

    def state(self) -> HandState:
        """One sync read; raises DeviceFault when a servo reports a hardware error alert."""
        readings = self._sync_read_once()
        self.cycles += 1
        fingers = {}
        for finger, r in readings.items():
            cal = self.settings.fingers[finger]
            error = None
            if r.temperature > self.settings.temperature_guard_c:
                self._hot.add(finger)
                error = (f"temperature {r.temperature} C over the {self.settings.temperature_guard_c:g} C "
                         "guard: not closing further until it cools")
            else:
                self._hot.discard(finger)
            fingers[finger] = FingerState(
                closure=min(1.0, max(0.0, cal.to_closure(r.position))),
                current_ma=cal.direction * r.current * self.model.current_ma_per_lsb,
                moving=bool(r.moving), error=error, temperature_c=float(r.temperature))
        for finger, r in readings.items():
            if r.hardware_error:
                raise DeviceFault(self._device(finger), f"hardware error alert: "
                                  f"{decode_hardware_error(r.hardware_error)}; torque is off until reboot")
        return HandState(fingers, self.clock.now() if self.clock else 0.0)

    def command(self, closure: Mapping[str, float]) -> None:
        unknown = set(closure) - set(self.fingers)
        if unknown:
            raise ValueError(f"unknown finger(s) {sorted(unknown)}; the hand has {', '.join(self.fingers)}")
        for finger, c in closure.items():
            cal = self.settings.fingers[finger]
            target = cal.to_counts(c)
            if finger in self._hot and finger in self._last:
                # temperature guard: never tighten a hot finger (docs/hardware.md §1, community logic)
                present = self._last[finger].position
                if cal.direction * (target - present) > 0:
                    target = present
            self._targets[finger] = target
        self._torque_wanted = True

    def flush(self) -> None:
        """The per-cycle ONE sync write of both goal positions."""
        if self._port is None:
            raise DeviceError(self._device(), "flush() before connect()")
        if self._torque_wanted and not self._torque_on:
            self._sync_write(ADDR_TORQUE_ENABLE, 1, {f: 1 for f in self.fingers})
            self._torque_on = True
        if self._targets:
            self._sync_write(ADDR_GOAL_POSITION, 4, self._targets)

    def set_current_limit_ma(self, current_ma: float) -> None:
        """Goal Current for both servos (caps the force in current-based position mode), at most the
        Current Limit."""
        self._goal_ma = min(current_ma, self._cap_ma)
        self._sync_write(ADDR_GOAL_CURRENT, 2, {f: self._current_lsb(self._goal_ma) for f in self.fingers})

    def cap_current_ma(self, current_ma: float) -> None:
        """The most current the servos may hold (the lower of this and the cell config's
        `current_limit_ma`), until the next cap. Before `connect` it becomes the Current Limit
        register (EEPROM, written with torque off), so the servos start under it; once connected the
        Goal Current is lowered to it now and the register follows at the next connect or reboot."""
        self._cap_ma = min(float(current_ma), self.settings.current_limit_ma)
        if self._sync_read is not None and self._goal_ma > self._cap_ma:
            self.set_current_limit_ma(self._cap_ma)

    def hold(self) -> None:
        """Target the present positions (read now when the bus answers, else the last reading)."""
        try:
            readings = self._sync_read_once()
        except DeviceError as e:
            if not self._last:
                raise
            log.warning("hold: using the last reading: %s", e)
            readings = self._last
        self._targets = {f: r.position for f, r in readings.items()}
        self._torque_wanted = True

    def open(self) -> None:
        self.command({f: 0.0 for f in self.fingers})

    def relax(self) -> None:
        self._sync_write(ADDR_TORQUE_ENABLE, 1, {f: 0 for f in self.fingers})
        self._torque_on = self._torque_wanted = False

    def reboot(self, fingers: tuple[str, ...] | None = None) -> None:
        """REBOOT the servos (clears a hardware error shutdown), then set them up again."""
        for finger in fingers or self.fingers:
            sid = self.settings.fingers[finger].servo_id
            self._txrx(finger, "reboot", lambda sid=sid: self._ph.reboot(self._port, sid), alert_ok=True)
            self._check_model(finger)
            self._configure(finger)
        self.hold()
        self.set_current_limit_ma(self.settings.default_current_ma)
        self._torque_on = False
        self.flush()

    def probe(self, fingers: tuple[str, ...] | None = None) -> list[ServoInfo]:
        """Read-only look at the servos (model, firmware, mode, errors) without configuring."""
        self._open_port()
        infos = []
        for finger in fingers or self.fingers:
            number, firmware = self._ping(finger)
            found = MODEL_BY_NUMBER.get(number)
            bits = self._read(finger, ADDR_HARDWARE_ERROR, 1, "read hardware error status")
            mode = self._read(finger, ADDR_OPERATING_MODE, 1, "read operating mode")
            infos.append(ServoInfo(
                finger=finger, servo_id=self.settings.fingers[finger].servo_id, model_number=number,
                model=found.name if found else KNOWN_OTHER_MODELS.get(number, "unknown model"),
                firmware=firmware, operating_mode=MODE_NAMES.get(mode, f"mode {mode}"),
                torque_on=bool(self._read(finger, ADDR_TORQUE_ENABLE, 1, "read torque enable")),
                hardware_error=decode_hardware_error(bits) if bits else None,
                temperature_c=self._read(finger, ADDR_PRESENT_TEMPERATURE, 1, "read temperature"),
                voltage_v=self._read(finger, ADDR_PRESENT_VOLTAGE, 2, "read input voltage") / 10.0))
        return infos

    def stats(self) -> dict[str, int]:
        return {"cycles": self.cycles, "retries": self.retry_count}


__all__ = ["DynamixelHand", "DynamixelHandSettings", "FingerCalibration", "ServoInfo"]
