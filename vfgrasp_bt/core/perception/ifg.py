"""The four grasp indices (IfG1-IfG4) monitored during the squeeze; the grasp is complete as soon
as any is satisfied, and that index, its value and the closure held make the grasp decision.

- IfG1 = sum over fingers of the squared centroid shift since the last frame (px^2); satisfied
  BELOW its threshold (the hand stopped), and only after a warm-up and for a window of frames,
  or a hand that has not started moving would count as stopped.
- IfG2 = object centroid shift from the first squeeze frame (px): Euclidean by default, the
  paper's signed sum (x0 - xt) + (y0 - yt) with `signed_ifg2=True`; satisfied above.
- IfG3 = mean 3D displacement per frame (mm) of tracked object points; satisfied above, in a frame
  where the hand itself hardly moved (a jump of the fingers carries the whole item along).
- IfG4 = (A_hand(0) - A_hand(t)) / A_obj(0): hand area hidden by the object; satisfied above.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass

from vfgrasp_bt.core.params import REQUIRED, check_fields, param
from vfgrasp_bt.core.perception.pipeline import Observation
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.perception.tracking import PointTracker, TrackStep
from vfgrasp_bt.core.types import FINGERS, Frame, PerFinger

INDEX_NAMES: tuple[str, str, str, str] = ("ifg1", "ifg2", "ifg3", "ifg4")


@dataclass(frozen=True)
class IfGThresholds:
    """Thresholds of the grasp indices (recipe `squeeze: {thresholds: ...}`). No field has a default:
    a recipe states them (the base recipe's `params:` holds the shared values)."""

    ifg1: float = param(REQUIRED, "px^2", (0, None),
                        "hand centroid shift per frame below which the hand has stopped")
    ifg2: float = param(REQUIRED, "px", (0, None), "object centroid shift since the squeeze began")
    ifg3: float = param(REQUIRED, "mm", (0, None), "mean 3D displacement of object points per frame")
    ifg4: float = param(REQUIRED, "1", (0, None), "hand area hidden by the object, share of object area")

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class IfGValues:
    """The indices at one frame (None: not computable here) against `thresholds`, which are
    satisfied, and the first satisfied index in order ifg1..ifg4 (`fired`, None while squeezing
    should go on)."""

    ifg1: float | None
    ifg2: float | None
    ifg3: float | None
    ifg4: float | None
    satisfied: tuple[bool, bool, bool, bool]
    fired: str | None
    thresholds: IfGThresholds
    frames: int = 0
    tracked_points: int = 0

    def computed(self) -> dict[str, float]:
        """The indices this frame could compute, in order ifg1..ifg4."""
        return {n: v for n in INDEX_NAMES if (v := getattr(self, n)) is not None}


@dataclass(frozen=True)
class StrainBound:
    """The squeeze's deformation limit, carried to the stages after it: the item's width when the
    squeeze began (mm, by `measure`: `image` or `width`) and the compression it may reach."""

    measure: str
    width0_mm: float
    max_strain: float


@dataclass(frozen=True)
class GraspDecision:
    """Which index ended the squeeze (ifg1..ifg4, or `strain` where the squeeze's deformation limit
    came first): its value and threshold, every threshold, the frames the indices ran for, the
    closure the hand holds from then on, and the squeeze's deformation limit when it watched one
    (a lift or place then tightens no further than it)."""

    index: str
    value: float
    threshold: float
    thresholds: IfGThresholds
    frames: int
    closure: PerFinger
    strain_bound: StrainBound | None = None


def threshold_values(thresholds: IfGThresholds) -> dict[str, float]:
    """The thresholds by index name, as floats (for records and messages)."""
    return {n: float(getattr(thresholds, n)) for n in INDEX_NAMES}


def grasp_decision(values: IfGValues, closure: Mapping[str, float]) -> GraspDecision | None:
    """The decision `values` make when an index fired (None while squeezing should go on)."""
    name = values.fired
    if name is None:
        return None
    value = getattr(values, name)
    return GraspDecision(name, value, threshold_values(values.thresholds)[name], values.thresholds, values.frames,
                         PerFinger(closure))


def ifg1_value(prev: Observation, cur: Observation) -> float | None:
    total = 0.0
    for name in FINGERS:
        a, b = prev.hand.fingers[name].centroid_px, cur.hand.fingers[name].centroid_px
        if a is None or b is None:
            return None
        total += (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2
    return total


def ifg2_value(start: tuple[float, float], cur: tuple[float, float], signed: bool) -> float:
    dx, dy = start[0] - cur[0], start[1] - cur[1]
    return dx + dy if signed else math.hypot(dx, dy)


def ifg4_value(hand_area0_px: float, hand_area_px: float, obj_area0_px: float) -> float | None:
    return (hand_area0_px - hand_area_px) / obj_area0_px if obj_area0_px > 0 else None


class GraspIndexMonitor:
    """IfG1-IfG4 from the first squeeze frame on: `start(frame, obs)`, then `update(frame, obs)`."""

    def __init__(self, thresholds: IfGThresholds, settings: PerceptionSettings | None = None,
                 signed_ifg2: bool = False, tracker: PointTracker | None = None):
        self.thresholds = thresholds
        self.settings = settings or PerceptionSettings()
        self.signed_ifg2 = signed_ifg2
        self.tracker = tracker or PointTracker(self.settings)
        self._prev: Observation | None = None
        self._obj0: tuple[float, float] | None = None
        self._obj_area0 = 0.0
        self._hand_area0 = 0.0
        self._frames = 0
        self._ifg1_recent: deque[float | None] = deque(maxlen=self.settings.ifg1_window_frames)
        self.last_track: TrackStep | None = None

    @property
    def started(self) -> bool:
        return self._prev is not None

    def start(self, frame: Frame, obs: Observation) -> None:
        """Take the baselines at the first squeeze frame (the object must be seen)."""
        if obs.obj is None:
            raise ValueError("the grasp indices need the object in the first squeeze frame")
        self._prev = obs
        self._obj0 = obs.obj.centroid_px
        self._obj_area0 = obs.obj.area_px
        self._hand_area0 = obs.hand.area_px
        self._frames = 0
        self._ifg1_recent.clear()
        self.tracker.seed(frame, obs.obj)
        self.last_track = None

    def update(self, frame: Frame, obs: Observation) -> IfGValues:
        if self._prev is None or self._obj0 is None:
            raise RuntimeError("GraspIndexMonitor.update before start")
        th = self.thresholds
        self._frames += 1
        v1 = ifg1_value(self._prev, obs)
        v2 = ifg2_value(self._obj0, obs.obj.centroid_px, self.signed_ifg2) if obs.obj is not None else None
        step = self.tracker.step(frame, obs.obj)
        self.last_track = step
        v3 = step.mean_displacement_mm
        v4 = ifg4_value(self._hand_area0, obs.hand.area_px, self._obj_area0)
        self._ifg1_recent.append(v1)
        s1 = (self._frames > self.settings.ifg1_warmup_frames
              and len(self._ifg1_recent) == self._ifg1_recent.maxlen
              and all(v is not None and v < th.ifg1 for v in self._ifg1_recent))
        still = self.settings.ifg3_hand_still_px2 <= 0 or (v1 is not None and v1 < self.settings.ifg3_hand_still_px2)
        sat = (s1, v2 is not None and v2 > th.ifg2, v3 is not None and v3 > th.ifg3 and still,
               v4 is not None and v4 > th.ifg4)
        fired = next((n for n, s in zip(INDEX_NAMES, sat, strict=True) if s), None)
        self._prev = obs
        return IfGValues(v1, v2, v3, v4, sat, fired, th, self._frames, len(step.points_px))
