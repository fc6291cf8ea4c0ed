"""`lift`: carry the object along the recipe's path while the drop and rotation guards watch."""

from __future__ import annotations

from py_trees.common import Status

from vfgrasp_bt import keys as K
from vfgrasp_bt.paths import Waypoint
from vfgrasp_bt.perception.guards import DropGuard, GuardReading, RotationGuard, finger_object_distance_px
from vfgrasp_bt.types import Pose

from ._common import closures
from ._path import PATH_PARAMS, plan_path
from .base import AsyncAction, Param


class Lift(AsyncAction):
    """Move the arm along a path (a preset with the paper's kind of disturbances, or waypoints)
    while the drop guard (object-to-fingers distance change) and the rotation guard (principal
    axis turn) run every frame. On a detection the `on_detection` policy reacts: `tighten` closes
    the fingers one step (the guards re-baseline), a bounded number of times; `fail` stops; `ignore`
    only records. Fails when the object is lost from view."""

    tag = "lift"
    params = (
        *PATH_PARAMS,
        Param("drop_px", float, 6.0, "px", (0.0, 500.0),
              "object-to-fingers distance change counted as slipping (0: drop guard off)"),
        Param("rotation_deg", float, 8.0, "deg", (0.0, 90.0),
              "object axis turn counted as rotating in the hand (0: rotation guard off)"),
        Param("orientation", str, "moments", doc="how the rotation guard reads the axis",
              choices=("moments", "pca")),
        Param("on_detection", str, "tighten", doc="reaction to a guard detection",
              choices=("tighten", "fail", "ignore")),
        Param("tighten_step", float, 0.03, "1", (0.0, 0.5), "closure added per tightening"),
        Param("max_tightens", int, 3, "1", (0, 50), "tightenings allowed; one more detection fails"),
        Param("max_closure", float, 0.98, "1", (0.05, 1.0), "tightening never closes beyond this"),
        Param("lost_frames", int, 3, "1", (1, 100), "frames in a row without the object that count as lost"),
        Param("lost_px", float, 40.0, "px", (1.0, 1000.0),
              "object-to-fingers distance change since the lift began that counts as lost (dropped)"),
    )
    reads = (K.OBSERVATION, K.HAND_STATE, K.ARM_STATE, K.CAMERA_FRAME)
    optional_reads = (K.GRASP_DECISION,)
    writes = (K.GUARD_EVENTS, K.REGRASP_REQUEST)
    uses = ("arm", "hand", "camera")

    def start(self) -> Status | None:
        cell = self.require_cell()
        obs = self.read(K.OBSERVATION)
        if obs is None or obs.obj is None or obs.hand.mean_centroid_px is None:
            return self.fail("the object and both fingers must be seen before the lift")
        self.fingers = tuple(cell.hand.fingers)
        decision = self.read(K.GRASP_DECISION) or {}
        present = closures(self.read(K.HAND_STATE), self.fingers)
        held = decision.get("closure") or present
        self.grip = {f: float(held.get(f, present[f])) for f in self.fingers}
        self.drop = DropGuard(self.p.drop_px) if self.p.drop_px > 0 else None
        self.rotation = RotationGuard(self.p.rotation_deg, self.p.orientation) if self.p.rotation_deg > 0 else None
        for g in (self.drop, self.rotation):
            if g is not None:
                g.start(obs)
        self.d0_px = finger_object_distance_px(obs)
        self.guard_events: list[dict[str, object]] = []
        self.write(K.GUARD_EVENTS, [])
        self.tightens = 0
        self.unseen = 0
        self.last_index = None
        arm = self.read(K.ARM_STATE)
        start_pose: Pose = arm.pose if arm is not None else cell.arm.pose()
        self.waypoints: list[Waypoint] = plan_path(self.p, start_pose)
        self.leg = -1
        self.motion = None
        self._next_leg()
        return None

    def _next_leg(self) -> bool:
        self.leg += 1
        if self.leg >= len(self.waypoints):
            self.motion = None
            return False
        w = self.waypoints[self.leg]
        self.motion = self.require_cell().arm.move_to(w.pose, w.speed_mm_s, w.accel_mm_s2)
        self.feedback_message = f"leg {self.leg + 1}/{len(self.waypoints)} to {w.pose}"
        return True

    def poll(self) -> Status:
        obs = self.read(K.OBSERVATION)
        frame = self.read(K.CAMERA_FRAME)
        hand = self.require_cell().hand
        hand.command(self.grip)
        if frame is not None and frame.index != self.last_index and obs is not None:
            self.last_index = frame.index
            status = self._guard(obs)
            if status is not None:
                return status
        if self.motion is not None:
            if self.motion.error is not None:
                return self.fail(f"arm move failed: {self.motion.error}")
            if self.motion.done() and not self._next_leg():
                self.emit("lifted", f"path done, {len(self.guard_events)} guard detection(s), "
                          f"{self.tightens} tightening(s)", tightens=self.tightens)
                return Status.SUCCESS
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"path not finished within {self.p.timeout_s:g} s")
        return Status.RUNNING

    def _guard(self, obs) -> Status | None:
        if obs.obj is None or obs.hand.mean_centroid_px is None:
            self.unseen += 1
            if self.unseen >= self.p.lost_frames:
                reason = f"object lost from view for {self.unseen} frames during the lift"
                self.write(K.REGRASP_REQUEST, reason)
                self.emit("object_lost", reason, snapshot=True)
                return self.fail(reason)
            return None
        self.unseen = 0
        d = finger_object_distance_px(obs)
        if d is not None and self.d0_px is not None and abs(d - self.d0_px) > self.p.lost_px:
            reason = (f"object left the fingers: {d - self.d0_px:+.1f} px from where it was held "
                      f"(limit {self.p.lost_px:g} px)")
            self.write(K.REGRASP_REQUEST, reason)
            self.emit("object_lost", reason, snapshot=True, value=round(d - self.d0_px, 2))
            return self.fail(reason)
        readings: list[tuple[str, GuardReading, str]] = []
        if self.drop is not None:
            readings.append(("drop", self.drop.update(obs), "px"))
        if self.rotation is not None:
            readings.append(("rotation", self.rotation.update(obs), "deg"))
        for kind, r, unit in readings:
            if not r.detected or r.lost or r.value is None:
                continue
            threshold = self.p.drop_px if kind == "drop" else self.p.rotation_deg
            event = {"kind": kind, "time_s": round(self.now(), 4), "value": round(r.value, 3),
                     "threshold": threshold, "leg": self.leg + 1}
            self.guard_events.append(event)
            self.write(K.GUARD_EVENTS, list(self.guard_events))
            what = "slipping" if kind == "drop" else "turning in the hand"
            self.emit(f"{kind}_detected", f"object {what}: {r.value:+.2f} {unit} (threshold {threshold:g} {unit})",
                      snapshot=True, value=round(r.value, 3), threshold=threshold, unit=unit)
            if self.p.on_detection == "fail":
                return self.fail(f"{kind} detected during the lift ({r.value:+.2f} {unit})")
            if self.p.on_detection == "tighten":
                if self.tightens >= self.p.max_tightens:
                    reason = (f"{kind} detected again after {self.tightens} tightening(s): "
                              f"the grip cannot hold the object")
                    self.write(K.REGRASP_REQUEST, reason)
                    return self.fail(reason)
                self.tightens += 1
                self.grip = {f: min(self.p.max_closure, c + self.p.tighten_step) for f, c in self.grip.items()}
                self.require_cell().hand.command(self.grip)
                self.emit("tighten", f"tightening {self.tightens}/{self.p.max_tightens}",
                          closure=round(max(self.grip.values()), 4), step=self.p.tighten_step)
                break  # one step per frame, however many guards fired
        return None

    def cancel(self) -> None:
        if self.motion is not None:
            self.motion.cancel()
        self.require_cell().arm.stop()
