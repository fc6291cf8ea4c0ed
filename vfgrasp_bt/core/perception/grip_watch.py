"""The in-hand watch while an item is carried (lift, place): the drop and rotation guards every
frame, the checks that the item left the hand (lost from view, far from where it was held, fallen
in one frame), and the reaction policy: tighten one step and re-baseline, fail, or only record.

`GripWatch.update` returns a `Verdict`: what to record, the grip to hold, and when the watch gives
up, why and whether a regrasp can help. The stage that owns the watch commands the hand and
writes the blackboard from it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from vfgrasp_bt.core.perception.geometry import region_elongation
from vfgrasp_bt.core.perception.guards import DropGuard, GuardReading, RotationGuard, finger_object_distance_px
from vfgrasp_bt.core.perception.pipeline import Observation
from vfgrasp_bt.core.types import PerFinger


@dataclass(frozen=True)
class GripWatchSettings:
    """The watch's thresholds and policy (the stage's parameters of the same names)."""

    drop_px: float           # object-to-fingers distance change counted as slipping (0: off)
    rotation_deg: float      # object axis turn counted as rotating in the hand (0: off)
    orientation: str         # how the rotation guard reads the axis: "moments" or "pca"
    min_elongation: float    # the rotation guard ignores a region rounder than this (major / minor)
    on_detection: str        # "tighten", "fail" or "ignore"
    inward: str              # a drop reading towards the palm: "react" like any, or only "note" it
    tighten_step: float      # closure added per tightening
    max_tightens: int        # tightenings allowed; one more detection fails
    settle_frames: int       # frames the guards pause after a tightening before re-baselining
    max_closure: float       # tightening never closes beyond this
    lost_frames: int         # frames in a row without the object that count as lost
    lost_px: float           # distance change since the watch began that counts as lost
    fall_px: float           # with the guards off, a one-frame growth that counts as a fall (0: off)


@dataclass(frozen=True)
class GuardEvent:
    """One guard detection while the item was carried: which guard, when (cell time, s), the change
    it read (px for drop, deg for rotation) against its threshold, the path leg and the stage."""

    kind: str
    time_s: float
    value: float
    threshold: float
    leg: int
    stage: str

    def __str__(self) -> str:
        return self.kind


@dataclass(frozen=True)
class WatchEvent:
    """An entry for the run record: kind, message, values, and whether to save the frame."""

    kind: str
    message: str
    values: Mapping[str, Any] = field(default_factory=dict)
    snapshot: bool = False


@dataclass(frozen=True)
class Verdict:
    """What the watch decided on one frame: the events to record and, when it gives up, why (and
    whether a regrasp can help, whether the item left the hand: a run with a drop is no success)."""

    events: tuple[WatchEvent, ...] = ()
    failure: str | None = None
    regrasp: bool = False
    tightened: bool = False
    dropped: bool = False


class GripWatch:
    """Drop / rotation guards and the lost checks with the tighten policy, frame by frame, from the
    grip `grip` and the observation `obs` the carry starts with. `what` names the stage in messages.
    With `max_strain` (the squeeze's deformation limit) a detection does not tighten an item
    compressed that far (the strain each `update` is given): the tightening would crush it."""

    def __init__(self, settings: GripWatchSettings, obs: Observation, grip: Mapping[str, float], what: str,
                 max_strain: float = 0.0):
        self.s = settings
        self.max_strain = max_strain   # no tightening once the item is this compressed (0: no limit)
        self.what = what
        self.grip = PerFinger(grip)
        self.drop = DropGuard(settings.drop_px) if settings.drop_px > 0 else None
        self.rotation = (RotationGuard(settings.rotation_deg, settings.orientation) if settings.rotation_deg > 0
                         else None)
        self._rebaseline(obs)
        self.d0_px = finger_object_distance_px(obs)
        self.d_last_px = self.d0_px
        self.tightens = 0
        self.unseen = 0
        self.settle = 0
        self.detections: tuple[GuardEvent, ...] = ()

    def _rebaseline(self, obs: Observation) -> None:
        for g in (self.drop, self.rotation):
            if g is not None:
                g.start(obs)

    def update(self, obs: Observation, now_s: float, leg: int, watch_guards: bool = True,
               strain: float | None = None) -> Verdict:
        """Judge one new frame; `watch_guards=False` (the place's final descent, where the table pushes
        the item) keeps only the lost and fall checks; `strain`: the item's compression now (None:
        not measured)."""
        s = self.s
        if obs.obj is None or obs.hand.mean_centroid_px is None:
            self.unseen += 1
            if self.unseen >= s.lost_frames:
                failure = f"object lost from view for {self.unseen} frames during the {self.what}"
                return _dropped(failure, WatchEvent("object_lost", failure, {}, snapshot=True))
            return Verdict()
        self.unseen = 0
        d = finger_object_distance_px(obs)
        if d is not None and self.d0_px is not None and abs(d - self.d0_px) > s.lost_px:
            failure = (f"object left the fingers during the {self.what}: {d - self.d0_px:+.1f} px from "
                       f"where it was held (limit {s.lost_px:g} px)")
            return _dropped(failure, WatchEvent("object_lost", failure, {"value": round(d - self.d0_px, 2)},
                                                snapshot=True))
        jump = None if d is None or self.d_last_px is None else d - self.d_last_px
        self.d_last_px = d
        if not watch_guards and jump is not None and s.fall_px > 0 and jump > s.fall_px:
            failure = (f"object fell out of the fingers during the {self.what}: {jump:+.1f} px in one frame "
                       f"(limit {s.fall_px:g} px)")
            return _dropped(failure, WatchEvent("object_lost", failure, {"value": round(jump, 2)}, snapshot=True))
        if self.settle > 0:
            self.settle -= 1
            if self.settle == 0:
                self._rebaseline(obs)
            return Verdict()
        if not watch_guards:
            self._rebaseline(obs)
            return Verdict()
        return self._guards(obs, now_s, leg, strain)

    def _readings(self, obs: Observation) -> list[tuple[str, GuardReading, str]]:
        readings: list[tuple[str, GuardReading, str]] = []
        if self.drop is not None:
            readings.append(("drop", self.drop.update(obs), "px"))
        if self.rotation is not None:
            assert obs.obj is not None
            if region_elongation(obs.obj.mask) < self.s.min_elongation:
                self.rotation.start(obs)  # a round region's axis means nothing: follow it silently
            else:
                readings.append(("rotation", self.rotation.update(obs), "deg"))
        return readings

    def _guards(self, obs: Observation, now_s: float, leg: int, strain: float | None) -> Verdict:
        s = self.s
        events: list[WatchEvent] = []
        for kind, r, unit in self._readings(obs):
            if not r.detected or r.lost or r.value is None:
                continue
            threshold = s.drop_px if kind == "drop" else s.rotation_deg
            self.detections = (*self.detections, GuardEvent(kind, now_s, r.value, threshold, leg, self.what))
            what = "slipping" if kind == "drop" else "turning in the hand"
            events.append(WatchEvent(f"{kind}_detected",
                                     f"object {what}: {r.value:+.2f} {unit} (threshold {threshold:g} {unit})",
                                     {"value": round(r.value, 3), "threshold": threshold, "unit": unit},
                                     snapshot=True))
            if kind == "drop" and r.value < 0 and s.inward == "note":
                continue   # noted above; the guard has re-baselined on it
            if s.on_detection == "fail":
                return Verdict(tuple(events), f"{kind} detected during the {self.what} ({r.value:+.2f} {unit})")
            if s.on_detection == "tighten":
                if self.max_strain > 0 and strain is not None and strain >= self.max_strain:
                    events.append(WatchEvent("tighten_refused", f"not tightening: the item is compressed "
                                             f"{strain:.3f}, at the squeeze's limit {self.max_strain:g}",
                                             {"strain": round(strain, 4), "max_strain": self.max_strain}))
                    return Verdict(tuple(events))
                if self.tightens >= s.max_tightens:
                    failure = (f"{kind} detected again after {self.tightens} tightening(s): "
                               f"the grip cannot hold the object")
                    return Verdict(tuple(events), failure, regrasp=True)
                self._tighten(obs)
                events.append(WatchEvent("tighten", f"tightening {self.tightens}/{s.max_tightens}",
                                         {"closure": round(max(self.grip.values()), 4), "step": s.tighten_step}))
                return Verdict(tuple(events), tightened=True)  # one step per frame, however many guards fired
        return Verdict(tuple(events))

    def _tighten(self, obs: Observation) -> None:
        s = self.s
        self.tightens += 1
        self.grip = PerFinger({f: min(s.max_closure, c + s.tighten_step) for f, c in self.grip.items()})
        self.settle = s.settle_frames
        if self.settle == 0:
            self._rebaseline(obs)


def _dropped(failure: str, event: WatchEvent) -> Verdict:
    """The item left the hand: fail, ask for a regrasp, and mark the run as one with a drop."""
    return Verdict((event,), failure, regrasp=True, dropped=True)
