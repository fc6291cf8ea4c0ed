"""What every driver provides. Calls are non-blocking (except `Camera.read`), units in names."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

from vfgrasp_bt.core.types import ArmState, Frame, HandState, Intrinsics, Pose


@runtime_checkable
class Clock(Protocol):
    def now(self) -> float:
        """Seconds on the cell's clock (simulated time on the sim cell)."""
        ...


@runtime_checkable
class Camera(Protocol):
    @property
    def intrinsics(self) -> Intrinsics: ...

    def start(self) -> None: ...

    def read(self, timeout_s: float) -> Frame:
        """The next frame; raises DeviceTimeout when none arrives within `timeout_s`."""
        ...

    def stop(self) -> None: ...


@runtime_checkable
class Hand(Protocol):
    fingers: tuple[str, ...]

    def connect(self) -> None: ...

    def command(self, closure: Mapping[str, float]) -> None:
        """Set target closure per finger in [0, 1] (0 open); sent at the next `flush`."""
        ...

    def set_current_limit_ma(self, current_ma: float) -> None: ...

    def state(self) -> HandState: ...

    def flush(self) -> None:
        """Send the latest commands (the runner's act step)."""
        ...

    def hold(self) -> None:
        """Keep the present closure (the default safe state, at limited current)."""
        ...

    def open(self) -> None: ...

    def relax(self) -> None:
        """Torque off."""
        ...

    def close(self) -> None:
        """Release the connection (not the fingers)."""
        ...


@runtime_checkable
class Motion(Protocol):
    def done(self) -> bool: ...

    def cancel(self) -> None: ...

    @property
    def error(self) -> str | None: ...


@runtime_checkable
class Arm(Protocol):
    def connect(self) -> None: ...

    def move_to(self, pose: Pose, speed_mm_s: float, accel_mm_s2: float | None = None) -> Motion:
        """Start a straight-line move; returns at once. `accel_mm_s2` None = the arm's default."""
        ...

    def pose(self) -> Pose: ...

    def stop(self) -> None:
        """Stop all motion now and drop queued moves."""
        ...

    def state(self) -> ArmState: ...

    def close(self) -> None: ...


@runtime_checkable
class ForceSensor(Protocol):
    def read(self) -> dict[str, float]:
        """Contact force per finger in newtons."""
        ...


@runtime_checkable
class Feeder(Protocol):
    """Whatever brings the next item into the cell: an operator, a conveyor, the simulator."""

    def request_object(self) -> None: ...

    def remove_object(self) -> None: ...


class CellView(Protocol):
    """What a behaviour sees of a cell: its devices, its clock and its config (never ground truth).

    `drivers.cell.Cell` is the implementation; the runner hands behaviours `Cell.for_behaviours()`
    with the hand and arm wrapped in the recipe's limit guards."""

    name: str
    camera: Camera
    hand: Hand
    arm: Arm
    clock: Clock
    force: ForceSensor | None
    feeder: Feeder | None
    config: Mapping[str, Any]
