"""What the T-42 hand driver is configured with (`DynamixelHandSettings`, one `FingerCalibration` per
finger, from the cell config's `hand:` section) and what a probe of its servos reports (`ServoInfo`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True)
class FingerCalibration:
    """Closure <-> encoder counts for one finger: closure 0 at `open_counts`, 1 at `closed_counts`.

    Defaults are Yale's T-42 constants 0.05 and 0.75 of a turn (docs/hardware.md §1); a mirrored finger
    simply has `closed_counts < open_counts`.
    """

    servo_id: int
    open_counts: int = 205
    closed_counts: int = 3071

    @property
    def direction(self) -> int:
        return 1 if self.closed_counts >= self.open_counts else -1

    def to_counts(self, closure: float) -> int:
        c = min(1.0, max(0.0, closure))
        return round(self.open_counts + c * (self.closed_counts - self.open_counts))

    def to_closure(self, counts: int) -> float:
        return (counts - self.open_counts) / (self.closed_counts - self.open_counts)


@dataclass(frozen=True)
class DynamixelHandSettings:
    port: str
    fingers: Mapping[str, FingerCalibration]
    baud: int = 1_000_000
    model: str = "XM430-W350"
    operating_mode: str = "current_based_position"
    current_limit_ma: float = 1000.0
    default_current_ma: float = 300.0
    profile_velocity: int = 0
    return_delay_us: int = 0
    retries: int = 2
    temperature_guard_c: float = 52.0
    name: str = "hand"


@dataclass(frozen=True)
class ServoInfo:
    """What a probe found on one servo (for `vfgrasp doctor`)."""

    finger: str
    servo_id: int
    model_number: int
    model: str
    firmware: int
    operating_mode: str
    torque_on: bool
    hardware_error: str | None
    temperature_c: int
    voltage_v: float
