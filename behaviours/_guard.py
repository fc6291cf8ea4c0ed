"""The in-hand watch's declaration and reaction, shared by `lift` and `place`: the guard
parameters, the watch settings from them, and applying a verdict of the floor's `GripWatch` to
the stage (record its events, command the grip, write the blackboard)."""

from __future__ import annotations

from typing import Any

from py_trees.common import Status

from behaviours.base import AsyncAction, Param, Params
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.grip_watch import GripWatch, GripWatchSettings, Verdict
from vfgrasp_bt.core.probe_geometry import StrainWatch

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
          "shrinks the distance and is not a fall"),
)



def watch_settings(p: Params, **fixed: Any) -> GripWatchSettings:
    """The watch settings from a stage's guard parameters; `fixed` sets those the stage does not declare."""
    return GripWatchSettings(**{q.name: getattr(p, q.name) for q in GUARD_PARAMS if q.name not in fixed}, **fixed)


class StrainFollow:
    """The squeeze's deformation limit (`GraspDecision.strain_bound`) followed through a carry: the
    item's compression against its width when the squeeze began, frame by frame (None: the squeeze
    watched no limit, or the width is not measured)."""

    def __init__(self, decision: Any):
        bound = getattr(decision, "strain_bound", None)
        self.max_strain = bound.max_strain if bound is not None else 0.0
        self.watch = StrainWatch(bound.measure, bound.width0_mm) if bound is not None else None

    def update(self, frame: Any, obs: Any) -> float | None:
        if self.watch is None or frame is None or obs is None or obs.obj is None:
            return None
        return self.watch.update(frame, obs.obj)


def react(b: AsyncAction, watch: GripWatch, v: Verdict) -> Status | None:
    """Record a verdict's events on stage `b` (lift / place) and apply it: command the grip, publish
    the detections and the held grip; FAILURE when the watch gave up, else None."""
    for e in v.events:
        b.emit(e.kind, e.message, snapshot=e.snapshot, **e.values)
    if v.events:
        b.write(K.GUARD_EVENTS, watch.detections)
    if v.tightened:
        b.require_cell().hand.command(watch.grip)
        b.write(K.HELD_GRIP, watch.grip)
    if v.failure is not None:
        if v.regrasp:
            b.write(K.REGRASP_REQUEST, v.failure)
        if v.dropped:
            b.write(K.ITEM_DROPPED, v.failure)
        return b.fail(v.failure)
    return None
