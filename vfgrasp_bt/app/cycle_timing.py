"""Cycle timing: how long each control cycle took from the frame's arrival (the camera read
returning) to the hand and arm commands being flushed, split by step.

    read      the rest of sense: hand, arm and force states
    perceive  the perceive child
    tick      the recipe tree (and any pre/post-tick handlers a user attached)
    act       flushing the commands
    total     the sum of the four

The camera is wrapped (`TimedCamera`) to note when a frame arrived; a py_trees visitor notes when
sense and perceive finished; the runner notes the end of the tick and of the act step. Times come
from `time.perf_counter_ns`, never from the cell clock (which, on the simulated cell, is simulated).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
import py_trees

STEPS = ("read", "perceive", "tick", "act", "total")


class TimedCamera:
    """A camera whose `read` notes when it returned a frame; everything else is the camera's."""

    def __init__(self, camera: Any, clock_ns: Callable[[], int] = time.perf_counter_ns):
        self.inner = camera
        self.clock_ns = clock_ns
        self.arrived_ns: int | None = None

    def read(self, timeout_s: float) -> Any:
        frame = self.inner.read(timeout_s)
        self.arrived_ns = self.clock_ns()
        return frame

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)


class StepVisitor(py_trees.visitors.VisitorBase):
    """Notes when the sense and perceive children finished ticking this cycle."""

    def __init__(self, sense: py_trees.behaviour.Behaviour, perceive: py_trees.behaviour.Behaviour | None,
                 clock_ns: Callable[[], int] = time.perf_counter_ns):
        super().__init__(full=False)
        self.sense, self.perceive, self.clock_ns = sense, perceive, clock_ns
        self.sensed_ns: int | None = None
        self.perceived_ns: int | None = None

    def initialise(self) -> None:
        self.sensed_ns = self.perceived_ns = None

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        if behaviour is self.sense:
            self.sensed_ns = self.clock_ns()
        elif behaviour is self.perceive:
            self.perceived_ns = self.clock_ns()


class CycleTimes:
    """The per-cycle step times of a run (ms) and their summary."""

    def __init__(self) -> None:
        self.series: dict[str, list[float]] = {s: [] for s in STEPS}
        self.frame_times_s: list[float] = []

    def add(self, arrived_ns: int, sensed_ns: int, perceived_ns: int, ticked_ns: int, acted_ns: int,
            frame_time_s: float | None = None) -> dict[str, float]:
        """One cycle from its five instants; returns its step times in ms (total = the sum of steps)."""
        ns = {"read": sensed_ns - arrived_ns, "perceive": perceived_ns - sensed_ns, "tick": ticked_ns - perceived_ns,
              "act": acted_ns - ticked_ns}
        ns["total"] = sum(ns.values())
        out = {s: v / 1e6 for s, v in ns.items()}
        for s in STEPS:
            self.series[s].append(out[s])
        if frame_time_s is not None:
            self.frame_times_s.append(frame_time_s)
        return out

    def period_ms(self) -> float:
        """The camera period: the median spacing of the frames' capture times (ms; 0 with fewer than two)."""
        if len(self.frame_times_s) < 2:
            return 0.0
        return float(np.median(np.diff(self.frame_times_s))) * 1000.0

    def summary(self) -> dict[str, Any]:
        period = self.period_ms()
        total = self.series["total"]
        steps = {}
        for s in STEPS:
            v = np.asarray(self.series[s], dtype=float)
            steps[s] = ({"p50": float(np.percentile(v, 50)), "p95": float(np.percentile(v, 95)), "max": float(v.max())}
                        if v.size else {"p50": 0.0, "p95": 0.0, "max": 0.0})
        return {"period_ms": period, "cycles": len(total),
                "overruns": sum(1 for t in total if period > 0 and t > period),
                "steps_ms": steps, "series_ms": {s: list(self.series[s]) for s in STEPS}}
