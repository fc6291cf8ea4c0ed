"""`timeout`: fail a child that runs longer than a duration on the CELL clock.

py_trees' own `Timeout` reads `time.monotonic()`, which is wrong for a simulated or replayed cell
whose time moves only when the camera is read; this one takes the clock in `setup(cell=...)`
(or `setup(clock=...)` in tests). A child that finishes on the tick the time runs out keeps its
result: the timeout never masks a success (py_trees PR #165).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from py_trees import behaviour, decorators
from py_trees.common import Status

if TYPE_CHECKING:
    from drivers.protocols import Clock


class ClockTimeout(decorators.Decorator):
    """Return FAILURE (and stop the child) once the child has been RUNNING for `duration_s`."""

    def __init__(self, name: str, child: behaviour.Behaviour, duration_s: float):
        super().__init__(name=name, child=child)
        self.duration_s = duration_s
        self.clock: Clock | None = None
        self.started_s = 0.0

    def setup(self, **kwargs: Any) -> None:
        cell = kwargs.get("cell")
        clock = kwargs.get("clock") or (cell.clock if cell is not None else None)
        if clock is not None:
            self.clock = clock

    def _now(self) -> float:
        if self.clock is None:
            raise RuntimeError(f"{self.name}: setup(cell=...) was not called, so the timeout has no clock")
        return self.clock.now()

    def initialise(self) -> None:
        self.started_s = self._now()
        self.feedback_message = ""

    def update(self) -> Status:
        elapsed_s = self._now() - self.started_s
        if self.decorated.status == Status.RUNNING and elapsed_s >= self.duration_s:
            self.feedback_message = f"timed out after {self.duration_s:g} s"
            self.decorated.stop(Status.INVALID)
            return Status.FAILURE
        if self.decorated.status == Status.RUNNING:
            self.feedback_message = f"{self.duration_s - elapsed_s:.3g} s left"
        return self.decorated.status
