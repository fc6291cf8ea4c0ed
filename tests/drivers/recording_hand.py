"""A mock hand that records what reaches it, for the guard's tests."""

from __future__ import annotations

from collections.abc import Mapping

from drivers.mock import ManualClock, MockHand
from vfgrasp_bt.core.types import HandState


class RecordingHand(MockHand):
    """A mock hand that logs what reaches it: commands with their time, and the states it gave."""

    def __init__(self, clock: ManualClock):
        super().__init__(clock)
        self.received: list[tuple[float, dict[str, float]]] = []
        self.states: list[tuple[float, dict[str, float]]] = []
        self.resets: list[float] = []

    def command(self, closure: Mapping[str, float]) -> None:
        self.received.append((self.clock.now(), dict(closure)))
        super().command(closure)

    def state(self) -> HandState:
        s = super().state()
        self.states.append((self.clock.now(), {f: s.closure(f) for f in self.fingers}))
        return s

    def hold(self) -> None:
        self.resets.append(self.clock.now())
        super().hold()
