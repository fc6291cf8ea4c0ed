"""Finger closures moving at a set speed towards per-finger limits: the squeeze closing on past
contact, a slow set-down opening the fingers. Each call to `advance` moves by speed x the cell
time since the last call, so the ramp is as fast whatever the tick rate."""

from __future__ import annotations

from collections.abc import Mapping

from vfgrasp_bt.core.types import PerFinger

AT_LIMIT = 1e-9  # a closure this close to its limit has reached it (float round-off)


class ClosureRamp:
    """From `start` towards `limits` at `speed_per_s` (closure per second): closing (up to each
    limit, never past it) or opening (down to it). `now_s` is the cell time the ramp starts at."""

    def __init__(self, start: Mapping[str, float], limits: Mapping[str, float], speed_per_s: float, now_s: float,
                 closing: bool = True):
        self._closure = dict(start)
        self.limits = PerFinger(limits)
        self.speed_per_s = speed_per_s
        self.closing = closing
        self._last_s = now_s

    @property
    def closure(self) -> PerFinger:
        """The closure to command now, per finger."""
        return PerFinger(self._closure)

    def advance(self, now_s: float) -> PerFinger:
        """Move by the time since the last call (never backwards in time) and return the closure."""
        step = self.speed_per_s * max(0.0, now_s - self._last_s)
        self._last_s = now_s
        for f, c in self._closure.items():
            limit = self.limits[f]
            self._closure[f] = min(limit, c + step) if self.closing else max(limit, c - step)
        return self.closure

    @property
    def at_limit(self) -> bool:
        """Every finger has reached its limit."""
        if self.closing:
            return all(c >= self.limits[f] - AT_LIMIT for f, c in self._closure.items())
        return all(c <= self.limits[f] + AT_LIMIT for f, c in self._closure.items())
