"""`squeeze`: close on slowly after contact until a grasp index (IfG1-4) says the grasp is complete."""

from __future__ import annotations

import dataclasses

from py_trees.common import Status

from behaviours._common import closures, fmt_closures, settings_of
from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.camera_mount import camera_in_hand_of
from vfgrasp_bt.core.perception.ifg import (
    GraspDecision,
    GraspIndexMonitor,
    IfGThresholds,
    StrainBound,
    grasp_decision,
    threshold_values,
)
from vfgrasp_bt.core.perception.turn import AxisTurn, TurnTracker
from vfgrasp_bt.core.probe_geometry import StrainWatch
from vfgrasp_bt.core.ramp import ClosureRamp
from vfgrasp_bt.core.types import PerFinger


class Squeeze(AsyncAction):
    """Close both fingers on slowly while IfG1-IfG4 are computed every frame; succeed as soon as
    any is satisfied (recording which, its value and the thresholds) and hold that closure. Fails
    when the closure travel or time limit comes first, or when the object turns by more than
    `rotation_deg` (its posture changed: a regrasp is requested). The turn is watched on every
    frame from the contact frame on, the settling frames included; `rotation_from` says how it is
    read: the region's principal axis, or the object's tracked texture in the hand frame.

    With `max_strain` the item's compression since contact is watched too (the pads' gap in the
    image, or its width from depth): where it reaches the limit the squeeze holds there, whatever
    the indices say, and records the grasp as completed by `strain`."""

    tag = "squeeze"
    params = (
        Param("thresholds", IfGThresholds,
              doc="IfG1-4 thresholds {ifg1 px^2, ifg2 px, ifg3 mm, ifg4 share of object area}"),
        Param("speed", float, 0.04, "1/s", (0.001, 1.0), "closing speed after contact (closure per second)"),
        Param("max_travel", float, 0.35, "1", (0.0, 1.0),
              "largest closure beyond contact before failing (the hand's crush limit)"),
        Param("max_closure", float, 0.98, "1", (0.05, 1.0), "absolute closure limit"),
        Param("signed_ifg2", bool, False, doc="use the paper's signed sum for IfG2 instead of the norm"),
        Param("rotation_deg", float, 0.0, "deg", (0.0, 90.0),
              "object turn during the squeeze that requests a regrasp (0: not watched)"),
        Param("rotation_from", str, "moments", choices=("moments", "tracked"),
              doc="how the turn is read: `moments`, the region's principal axis in the image; `tracked`, "
                  "the rigid turn about the hand's z axis of the object's texture tracked frame to frame, "
                  "taken into the hand frame with depth through the cell's camera_in_hand mount (needs it; "
                  "a nearly round or finger-occluded item has no reliable principal axis)"),
        Param("min_elongation", float, 1.25, "1", (1.0, 10.0),
              "moments: the turn is not judged while the region is nearly round (major / minor axis ratio "
              "below this): its principal axis is noise and flips when the item is squashed"),
        Param("settle_frames", int, 0, "1", (0, 100),
              "frames after contact before the indices start (baselines taken then): an item settling "
              "between the pads moves as a whole, which IfG2/IfG3 would read as a push or a deformation"),
        Param("max_strain", float, 0.0, "1", (0.0, 0.9),
              "hold where the item's compression since contact reaches this share of its width (0: not "
              "watched): a deformation limit under the product's damage strain, for an index that fires late"),
        Param("strain_from", str, "image", choices=("image", "width"),
              doc="how max_strain measures the width: `image`, the pads' gap at their contact band; "
                  "`width`, the item's extent along the closing axis from depth"),
        Param("timeout_s", float, 20.0, "s", (0.1, 300.0), "fail when no index is satisfied by then"),
    )
    reads = (K.CAMERA_FRAME, K.OBSERVATION, K.HAND_STATE, K.CONTACT_CLOSURE, K.OBJECT_MODEL)
    optional_reads = (K.PERCEPTION_SETTINGS,)
    writes = (K.IFG, K.GRASP_DECISION, K.REGRASP_REQUEST)
    uses = ("hand", "camera")

    def start(self) -> Status | None:
        hand = self.require_cell().hand
        fingers = tuple(hand.fingers)
        frame, obs = self.read(K.CAMERA_FRAME), self.read(K.OBSERVATION)
        if frame is None or obs is None or obs.obj is None:
            return self.fail("the object is not seen at the start of the squeeze")
        self.write(K.GRASP_DECISION, None)
        self.monitor = GraspIndexMonitor(self.p.thresholds, settings_of(self), signed_ifg2=self.p.signed_ifg2)
        self.settling = self.p.settle_frames
        if self.settling == 0:
            self.monitor.start(frame, obs)
        contact = self.read(K.CONTACT_CLOSURE) or {}
        present = closures(self.read(K.HAND_STATE), fingers)
        base = {f: float(contact.get(f, present[f])) for f in fingers}
        limits = {f: min(self.p.max_closure, base[f] + self.p.max_travel) for f in fingers}
        self.ramp = ClosureRamp(base, limits, self.p.speed, self.now())
        self.last_index = frame.index
        self.turn: AxisTurn | TurnTracker | None = None
        if self.p.rotation_deg > 0 and self.p.rotation_from == "tracked":
            mount = camera_in_hand_of(self.require_cell().config)
            if mount is None:
                return self.fail("rotation_from tracked needs the cell config's camera_in_hand mount")
            self.turn = TurnTracker(mount)
        elif self.p.rotation_deg > 0:
            self.turn = AxisTurn(self.p.min_elongation)
        if self.turn is not None:
            self.turn.start(frame, obs.obj)
        self.strain = StrainWatch(self.p.strain_from) if self.p.max_strain > 0 else None
        if self.strain is not None:
            self.strain.update(frame, obs.obj)
        self.frames = 0
        self.feedback_message = f"squeezing from {fmt_closures(base)}"
        return None

    def _advance(self) -> None:
        self.require_cell().hand.command(self.ramp.advance(self.now()))

    def poll(self) -> Status:
        frame, obs = self.read(K.CAMERA_FRAME), self.read(K.OBSERVATION)
        if frame is None or obs is None or frame.index == self.last_index:
            self.require_cell().hand.command(self.ramp.closure)
            return Status.RUNNING
        self.last_index = frame.index
        self.frames += 1
        turned = self._turn(frame, obs)
        if turned is not None:
            return turned
        if self.strain is not None and obs.obj is not None:
            strain = self.strain.update(frame, obs.obj)
            if strain is not None and strain >= self.p.max_strain:
                return self._complete(GraspDecision("strain", strain, self.p.max_strain, self.p.thresholds,
                                                    self.frames, PerFinger(self.ramp.closure)))
        if self.settling > 0:
            self.settling -= 1
            if self.settling == 0:
                if obs.obj is None:
                    return self.fail("the object is not seen once it settled between the pads")
                self.monitor.start(frame, obs)  # the turn is still judged from the contact frame
            if self.ramp.at_limit:
                return self.fail(f"closure limit reached ({fmt_closures(self.ramp.closure)}) while the object "
                                 f"settled")
            self._advance()
            self.feedback_message = f"settling ({self.settling} frame(s) to go)"
            return Status.RUNNING
        values = self.monitor.update(frame, obs)
        self.write(K.IFG, values)
        decision = grasp_decision(values, self.ramp.closure)
        if decision is not None:
            return self._complete(decision)
        if self.ramp.at_limit:
            return self.fail(f"closure limit reached ({fmt_closures(self.ramp.closure)}) before any grasp "
                             f"index was satisfied", **{n: round(v, 4) for n, v in values.computed().items()})
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"no grasp index satisfied within {self.p.timeout_s:g} s")
        self._advance()
        self.feedback_message = "squeezing: " + ", ".join(f"{n} {v:.3g}" for n, v in values.computed().items())
        return Status.RUNNING

    def _turn(self, frame, obs) -> Status | None:
        """The rotation watch, every frame from the contact frame on (the settling frames too: a
        settle moves the item, a turn past the limit is still a changed posture)."""
        if self.turn is None or obs.obj is None:
            return None
        turned = self.turn.update(frame, obs.obj)
        if turned is None or abs(turned) <= self.p.rotation_deg:
            return None
        reason = f"object turned {turned:+.1f} deg during the squeeze (limit {self.p.rotation_deg:g} deg)"
        self.write(K.REGRASP_REQUEST, reason)
        self.emit("rotation_detected", reason, snapshot=True, angle_deg=round(turned, 2),
                  threshold_deg=self.p.rotation_deg, rotation_from=self.p.rotation_from)
        return self.fail(reason)

    def _complete(self, decision: GraspDecision) -> Status:
        if self.strain is not None and self.strain.width0_mm:
            # the stages after the squeeze tighten no further than its deformation limit
            decision = dataclasses.replace(decision, strain_bound=StrainBound(
                self.p.strain_from, self.strain.width0_mm, self.p.max_strain))
        self.write(K.GRASP_DECISION, decision)
        self.require_cell().hand.command(decision.closure)  # hold: squeezing on would only add force
        name, value, th = decision.index, decision.value, threshold_values(decision.thresholds)
        if name == "strain":
            message = f"compression {value:.3f} reached max_strain {decision.threshold:g}: holding there"
        else:
            side = "below" if name == "ifg1" else "above"
            message = f"{name.upper()} = {value:.3g} {side} its threshold {th[name]:g}"
        watched = {} if self.strain is None else {"strain": round(self.strain.strain, 4)}
        self.emit("grasp_complete", message, snapshot=True, index=name, value=value, threshold=decision.threshold,
                  thresholds=th, frames=decision.frames, **watched)
        self.feedback_message = f"grasp complete by {name}"
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        # the indices mean nothing outside the squeeze: stop plotting them
        if getattr(self, "_started", False):
            self.write(K.IFG, None)
        super().terminate(new_status)

    def cancel(self) -> None:
        # stop closing; keep the present grip (what the safe state also does)
        hand = self.require_cell().hand
        hand.command(closures(self.read(K.HAND_STATE), tuple(hand.fingers)))
