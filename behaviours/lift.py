"""`lift`: carry the object along the recipe's path while the drop and rotation guards watch."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from behaviours._common import closures
from behaviours._guard import GUARD_PARAMS, HELD_GRIP, ITEM_DROPPED, ITEM_RISE_MM, GripWatch, react
from behaviours._path import PATH_PARAMS, plan_path
from behaviours.base import AsyncAction
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.camera_mount import camera_in_hand_of
from vfgrasp_bt.core.lift_paths import Waypoint
from vfgrasp_bt.core.perception.geometry import object_depth_pixels
from vfgrasp_bt.core.types import Pose


class Lift(AsyncAction):
    """Move the arm along a path (a preset with the paper's kind of disturbances, or waypoints)
    while the drop guard (object-to-fingers distance change) and the rotation guard (principal
    axis turn) run every frame. On a detection the `on_detection` policy reacts: `tighten` closes
    the fingers one step (the guards re-baseline), a bounded number of times; `fail` stops; `ignore`
    only records. The rotation guard ignores a nearly round region (`min_elongation`), whose axis
    flips when it is squashed. Fails when the object is lost from view or leaves the fingers.
    With the cell's camera mount it also follows how far the item's top rises in the world (arm
    height plus the top of its depth points in the hand frame): an item that never rose was left on
    the table by fingers sliding up over it, not dropped (`regrasp` can tell the two apart)."""

    tag = "lift"
    params = (*PATH_PARAMS, *GUARD_PARAMS)
    reads = (K.OBSERVATION, K.HAND_STATE, K.ARM_STATE, K.CAMERA_FRAME)
    optional_reads = (K.GRASP_DECISION,)
    writes = (K.GUARD_EVENTS, K.REGRASP_REQUEST, HELD_GRIP, ITEM_DROPPED, ITEM_RISE_MM)
    uses = ("arm", "hand", "camera")

    def start(self) -> Status | None:
        cell = self.require_cell()
        obs = self.read(K.OBSERVATION)
        if obs is None or obs.obj is None or obs.hand.mean_centroid_px is None:
            return self.fail("the object and both fingers must be seen before the lift")
        self.fingers = tuple(cell.hand.fingers)
        decision = self.read(K.GRASP_DECISION) or {}
        present = closures(self.read(K.HAND_STATE), self.fingers)
        # the grip to keep: the squeeze's decision, else what the hand was last told (a force servo's or
        # a probe's last command: a loaded finger lags it, so its present closure would loosen the grip)
        held = decision.get("closure") or getattr(cell.hand, "commanded", None) or present
        self.watch = GripWatch(self.p, obs, {f: float(held.get(f, present[f])) for f in self.fingers}, "lift")
        self.write(K.GUARD_EVENTS, [])
        self.write(HELD_GRIP, dict(self.watch.grip))
        self.last_index = None
        self.mount = camera_in_hand_of(cell.config)
        self.top0_mm: float | None = None
        self.rise_mm = 0.0
        arm = self.read(K.ARM_STATE)
        start_pose: Pose = arm.pose if arm is not None else cell.arm.pose()
        self.waypoints: list[Waypoint] = plan_path(self.p, start_pose)
        self.leg = -1
        self.motion = None
        self._next_leg()
        return None

    @property
    def tightens(self) -> int:
        return self.watch.tightens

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
        hand.command(self.watch.grip)
        if frame is not None and frame.index != self.last_index and obs is not None:
            self.last_index = frame.index
            self._follow_rise(frame, obs)
            status = self._guard(obs)
            if status is not None:
                return status
        if self.motion is not None:
            if self.motion.error is not None:
                return self.fail(f"arm move failed: {self.motion.error}")
            if self.motion.done() and not self._next_leg():
                self.emit("lifted", f"path done, {len(self.watch.detections)} guard detection(s), "
                          f"{self.tightens} tightening(s)", tightens=self.tightens)
                return Status.SUCCESS
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"path not finished within {self.p.timeout_s:g} s")
        return Status.RUNNING

    def _follow_rise(self, frame, obs) -> None:
        """The item top's world height now against the lift's first frame; the largest rise so far."""
        arm = self.read(K.ARM_STATE)
        if self.mount is None or arm is None or obs.obj is None:
            return
        uv, z = object_depth_pixels(frame, obs.obj)
        if len(z) < 10:
            return
        top = float(np.quantile(self.mount.pixels_to_hand_mm(frame.intrinsics, uv, z)[:, 2], 0.95))
        world_top = float(arm.pose.z_mm) + top
        if self.top0_mm is None:
            self.top0_mm = world_top
        self.rise_mm = max(self.rise_mm, world_top - self.top0_mm)
        self.write(ITEM_RISE_MM, round(self.rise_mm, 2))

    def _guard(self, obs) -> Status | None:
        v = self.watch.update(obs, self.now(), self.leg + 1)
        return react(self, v)

    def cancel(self) -> None:
        if self.motion is not None:
            self.motion.cancel()
        self.require_cell().arm.stop()
