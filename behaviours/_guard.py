"""The in-hand watch `lift` and `place` share: the drop and rotation guards every frame, the
object-lost checks, and the reaction policy (tighten one step and re-baseline, fail, or ignore)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import cv2

from behaviours.base import Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.guards import DropGuard, GuardReading, RotationGuard, finger_object_distance_px
from vfgrasp_bt.core.perception.pipeline import Observation

HELD_GRIP, ITEM_DROPPED, ITEM_RISE_MM = K.HELD_GRIP, K.ITEM_DROPPED, K.ITEM_RISE_MM

GUARD_PARAMS: tuple[Param, ...] = (
    Param("drop_px", float, 6.0, "px", (0.0, 500.0),
          "object-to-fingers distance change counted as slipping (0: drop guard off)"),
    Param("rotation_deg", float, 8.0, "deg", (0.0, 90.0),
          "object axis turn counted as rotating in the hand (0: rotation guard off)"),
    Param("orientation", str, "moments", doc="how the rotation guard reads the axis", choices=("moments", "pca")),
    Param("min_elongation", float, 1.25, "1", (1.0, 10.0),
          "the rotation guard ignores a nearly round region (major / minor axis ratio below this): its "
          "principal axis is noise and flips when the item is squashed"),
    Param("on_detection", str, "tighten", doc="reaction to a guard detection", choices=("tighten", "fail", "ignore")),
    Param("inward", str, "react", doc="a drop-guard reading towards the palm (the object-to-fingers distance shrank: "
          "the item pushed up into the hand, as a wedged item squeezed out of converging pads is, not falling): "
          "react to it like any detection, or only note it (tightening squeezes a wedged item out faster)",
          choices=("react", "note")),
    Param("tighten_step", float, 0.03, "1", (0.0, 0.5), "closure added per tightening"),
    Param("max_tightens", int, 3, "1", (0, 50), "tightenings allowed; one more detection fails"),
    Param("settle_frames", int, 4, "1", (0, 100),
          "after a tightening the guards pause this many frames, then re-baseline (the grip takes effect)"),
    Param("max_closure", float, 0.98, "1", (0.05, 1.0), "tightening never closes beyond this"),
    Param("lost_frames", int, 3, "1", (1, 100), "frames in a row without the object that count as lost"),
    Param("lost_px", float, 40.0, "px", (1.0, 1000.0),
          "object-to-fingers distance change since the watch began that counts as lost (dropped)"),
    Param("fall_px", float, 6.0, "px", (0.0, 500.0),
          "where the guards are off (the place's final descent), a growth of the object-to-fingers "
          "distance in one frame that counts as the item falling out: the run fails (0: not watched). "
          "Free fall covers 5 mm (~9 px) in a frame; the table pushes the item up into the hand, which "
          "shrinks the distance (measured -9 px on a sausage) and is not a fall"),
)


def elongation(obs: Observation) -> float:
    """Major / minor axis ratio of the object region from its second-order moments (1: round)."""
    if obs.obj is None:
        return 1.0
    m = cv2.moments(obs.obj.mask, binaryImage=True)
    if m["m00"] <= 0:
        return 1.0
    a, b, c = m["mu20"], m["mu11"], m["mu02"]
    root = math.sqrt(max(0.0, ((a - c) / 2) ** 2 + b * b))
    major, minor = (a + c) / 2 + root, (a + c) / 2 - root
    return math.sqrt(major / minor) if minor > 1e-9 else math.inf


@dataclass
class Verdict:
    """What the watch decided on one frame: the events to record and, when it gives up, why."""

    events: list[tuple[str, str, dict[str, Any]]] = field(default_factory=list)
    failure: str | None = None
    regrasp: bool = False
    tightened: bool = False
    dropped: bool = False  # the item left the hand: a run with a drop is not a success


class GripWatch:
    """Drop / rotation guards and the lost checks with the tighten policy, frame by frame."""

    def __init__(self, p: Any, obs: Observation, grip: dict[str, float], what: str):
        self.p = p
        self.what = what  # "lift" or "place", for messages
        self.grip = dict(grip)
        self.drop = DropGuard(p.drop_px) if p.drop_px > 0 else None
        self.rotation = RotationGuard(p.rotation_deg, p.orientation) if p.rotation_deg > 0 else None
        self._rebaseline(obs)
        self.d0_px = finger_object_distance_px(obs)
        self.d_last_px = self.d0_px
        self.tightens = 0
        self.unseen = 0
        self.settle = 0
        self.detections: list[dict[str, object]] = []

    def _rebaseline(self, obs: Observation) -> None:
        for g in (self.drop, self.rotation):
            if g is not None:
                g.start(obs)

    def update(self, obs: Observation, now_s: float, leg: int, watch_guards: bool = True) -> Verdict:
        v = Verdict()
        if obs.obj is None or obs.hand.mean_centroid_px is None:
            self.unseen += 1
            if self.unseen >= self.p.lost_frames:
                v.failure = f"object lost from view for {self.unseen} frames during the {self.what}"
                v.regrasp = v.dropped = True
                v.events.append(("object_lost", v.failure, {}))
            return v
        self.unseen = 0
        d = finger_object_distance_px(obs)
        if d is not None and self.d0_px is not None and abs(d - self.d0_px) > self.p.lost_px:
            v.failure = (f"object left the fingers during the {self.what}: {d - self.d0_px:+.1f} px from "
                         f"where it was held (limit {self.p.lost_px:g} px)")
            v.regrasp = v.dropped = True
            v.events.append(("object_lost", v.failure, {"value": round(d - self.d0_px, 2)}))
            return v
        jump = None if d is None or self.d_last_px is None else d - self.d_last_px
        self.d_last_px = d
        if not watch_guards and jump is not None and self.p.fall_px > 0 and jump > self.p.fall_px:
            v.failure = (f"object fell out of the fingers during the {self.what}: {jump:+.1f} px in one frame "
                         f"(limit {self.p.fall_px:g} px)")
            v.regrasp = v.dropped = True
            v.events.append(("object_lost", v.failure, {"value": round(jump, 2)}))
            return v
        if self.settle > 0:
            self.settle -= 1
            if self.settle == 0:
                self._rebaseline(obs)
            return v
        if not watch_guards:
            self._rebaseline(obs)
            return v
        readings: list[tuple[str, GuardReading, str]] = []
        if self.drop is not None:
            readings.append(("drop", self.drop.update(obs), "px"))
        if self.rotation is not None:
            if elongation(obs) < self.p.min_elongation:
                self.rotation.start(obs)  # a round region's axis means nothing: follow it silently
            else:
                readings.append(("rotation", self.rotation.update(obs), "deg"))
        for kind, r, unit in readings:
            if not r.detected or r.lost or r.value is None:
                continue
            threshold = self.p.drop_px if kind == "drop" else self.p.rotation_deg
            self.detections.append({"kind": kind, "time_s": round(now_s, 4), "value": round(r.value, 3),
                                    "threshold": threshold, "leg": leg, "stage": self.what})
            what = "slipping" if kind == "drop" else "turning in the hand"
            v.events.append((f"{kind}_detected",
                             f"object {what}: {r.value:+.2f} {unit} (threshold {threshold:g} {unit})",
                             {"value": round(r.value, 3), "threshold": threshold, "unit": unit, "snapshot": True}))
            if kind == "drop" and r.value < 0 and self.p.inward == "note":
                continue   # noted above; the guard has re-baselined on it
            if self.p.on_detection == "fail":
                v.failure = f"{kind} detected during the {self.what} ({r.value:+.2f} {unit})"
                return v
            if self.p.on_detection == "tighten":
                if self.tightens >= self.p.max_tightens:
                    v.failure = (f"{kind} detected again after {self.tightens} tightening(s): "
                                 f"the grip cannot hold the object")
                    v.regrasp = True
                    return v
                self.tightens += 1
                self.grip = {f: min(self.p.max_closure, c + self.p.tighten_step) for f, c in self.grip.items()}
                self.settle = self.p.settle_frames
                if self.settle == 0:
                    self._rebaseline(obs)
                v.tightened = True
                v.events.append(("tighten", f"tightening {self.tightens}/{self.p.max_tightens}",
                                 {"closure": round(max(self.grip.values()), 4), "step": self.p.tighten_step}))
                break  # one step per frame, however many guards fired
        return v


def react(b: Any, v: Verdict) -> Any:
    """Record a verdict's events on behaviour `b` (lift / place) and apply it: command the grip,
    publish detections and the held grip; return FAILURE when the watch gave up, else None."""
    for kind, message, values in v.events:
        values = dict(values)
        snapshot = bool(values.pop("snapshot", kind == "object_lost"))
        b.emit(kind, message, snapshot=snapshot, **values)
    if v.events:
        b.write(K.GUARD_EVENTS, list(b.watch.detections))
    if v.tightened:
        b.require_cell().hand.command(b.watch.grip)
        b.write(HELD_GRIP, dict(b.watch.grip))
    if v.failure is not None:
        if v.regrasp:
            b.write(K.REGRASP_REQUEST, v.failure)
        if v.dropped:
            b.write(ITEM_DROPPED, v.failure)
        return b.fail(v.failure)
    return None
