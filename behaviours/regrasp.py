"""`regrasp`: open, look again, and re-approach centred on the object (bounded)."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours._common import closures, preshape_closure
from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.camera_mount import camera_in_hand_of
from vfgrasp_bt.core.perception.item_position import across_centre_mm, along_mm, correction_mm, shifted_pose


class Regrasp(AsyncAction):
    """First run in an attempt loop: nothing to redo, succeed at once. Each later run (the
    previous attempt failed: the object turned as the fingers closed on it or in the squeeze, a
    guard gave up, ...) opens the hand, returns to the approach pose, finds the object again with
    its colour model and shifts the approach to centre the fingers on it: along the closing axis
    from its image offset to the fingers' midline, and (`across`) across the fingers from its depth
    points taken into the hand frame through the cell's `camera_in_hand` mount. An item dropped
    after the lift began ends the run (unless `recover_drops`), except one the lift left on the
    table (its top never rose `left_behind_mm`), and so does an item no grip the limits allow
    carries (`/grasp/grip_exhausted`: e.g. a probe found it too soft to carry; a regrasp would only
    press it again). Fails when the object is not seen or after `max_regrasps`.
    With `centre_first` the first run centres the open hand the same way before the fingers first
    close (no regrasp is counted)."""

    tag = "regrasp"
    params = (
        Param("max_regrasps", int, 2, "1", (0, 20), "regrasps allowed in a run"),
        Param("open_closure", float, 0.0, "1", (0.0, 1.0),
              "closure the hand opens to (after a low `approach`, at least its pre-shape)"),
        Param("centre", bool, True, doc="shift the approach to centre the fingers on the object"),
        Param("centre_first", bool, False,
              doc="centre on the first attempt too, before the fingers first close: an item lying off the "
                  "fingers' midline is pushed by the first finger to touch it, and one held off its centre "
                  "of mass along the pads pivots out of them when lifted"),
        Param("across", bool, True,
              doc="also centre across the fingers (hand y, the pads' width) from the depth image; needs "
                  "the cell config's camera_in_hand mount (without it only the closing axis is corrected)"),
        Param("cap_share", float, 0.3, "1", (0.05, 1.0),
              "across: the share of the object's seen height, from its top, whose points locate it"),
        Param("max_shift_mm", float, 15.0, "mm", (0.0, 100.0), "largest approach correction per axis"),
        Param("min_shift_mm", float, 1.0, "mm", (0.0, 50.0), "smaller offsets are not corrected"),
        Param("settle_frames", int, 4, "1", (0, 100), "frames to wait after opening before looking"),
        Param("speed_mm_s", float, 60.0, "mm/s", (1.0, 1000.0), "arm speed of the re-approach"),
        Param("timeout_s", float, 10.0, "s", (0.1, 120.0), "fail when the regrasp is not done by then"),
        Param("recover_drops", bool, False,
              doc="regrasp an item that was dropped after the lift began (success means 'grasped and not "
                  "dropped', so by default a drop fails the run; when allowed, the run records that it "
                  "recovered from a drop)"),
        Param("left_behind_mm", float, 0.0, "mm", (0.0, 50.0),
              "an item lost in the lift whose top never rose more than this (the lift follows it in depth: "
              "the fingers slid up over it and left it on the table) is regrasped without recover_drops "
              "(0: every loss after the lift began counts as a drop)"),
    )
    reads = (K.HAND_STATE, K.OBJECT_MODEL)
    optional_reads = (K.REGRASP_REQUEST, K.GRIP_EXHAUSTED, K.GRASP_APPROACH, K.OBJECT_OBS, K.HAND_OBS,
                      K.CAMERA_FRAME, K.ARM_STATE, K.PERCEPTION_SETTINGS, K.REGRASP_COUNT, K.ITEM_DROPPED,
                      K.ITEM_RISE_MM, K.GRASP_PRESHAPE)
    writes = (K.REGRASP_COUNT, K.REGRASP_REQUEST, K.ITEM_DROPPED)
    uses = ("hand", "arm", "camera")

    def __init__(self, name: str | None = None, **params):
        super().__init__(name, **params)
        self.runs = 0

    def start(self) -> Status | None:
        self.runs += 1
        count = int(self.read(K.REGRASP_COUNT) or 0)
        self.write(K.REGRASP_COUNT, count)
        self.first = self.runs == 1
        if self.first:
            self.write(K.REGRASP_REQUEST, "")
            if not (self.p.centre_first and self.p.centre):
                self.feedback_message = "first attempt: nothing to redo"
                return Status.SUCCESS
            self.reason, self.dropped, self.left_on_table = "", "", False
            self._prepare(self.require_cell())
            self.phase = "look"  # the hand waits open at the grasp pose
            self.feedback_message = "first attempt: centring on the item"
            return None
        self.reason = self.read(K.REGRASP_REQUEST) or "the previous attempt failed"
        self.dropped = self.read(K.ITEM_DROPPED) or ""
        self.left_on_table = bool(self.dropped) and self._left_behind()
        if self.dropped and not self.p.recover_drops and not self.left_on_table:
            return self.fail(f"the item was dropped ({self.dropped}): a run with a drop is not a success "
                             f"(recover_drops is off)")
        exhausted = self.read(K.GRIP_EXHAUSTED)
        if exhausted:
            return self.fail(f"not regrasped: {exhausted}")
        if count >= self.p.max_regrasps:
            return self.fail(f"regrasp limit {self.p.max_regrasps} reached (last: {self.reason})")
        cell = self.require_cell()
        self._prepare(cell)
        cell.hand.command(dict.fromkeys(self.fingers, self.open_closure))
        self.phase = "open"
        self.feedback_message = f"regrasp {count + 1}: opening ({self.reason})"
        return None

    def _prepare(self, cell) -> None:
        self.fingers = tuple(cell.hand.fingers)
        self.open_closure = max(self.p.open_closure, preshape_closure(self.read(K.GRASP_PRESHAPE)))
        self.motion = None
        self.frames = 0
        self.last_index = None
        self.shift_mm = 0.0
        self.shift_y_mm = 0.0
        self.mount = camera_in_hand_of(cell.config)

    def _left_behind(self) -> bool:
        """The lost item never rose more than left_behind_mm (as the lift followed it in depth)."""
        rise = self.read(K.ITEM_RISE_MM)
        self.risen_mm = float(rise) if rise is not None else math.inf
        return self.p.left_behind_mm > 0 and self.risen_mm <= self.p.left_behind_mm

    def poll(self) -> Status:
        cell = self.require_cell()
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"regrasp not done within {self.p.timeout_s:g} s (phase {self.phase})")
        frame = self.read(K.CAMERA_FRAME)
        new_frame = frame is not None and frame.index != self.last_index
        if new_frame:
            self.last_index = frame.index
        if self.phase == "open":
            cell.hand.command(dict.fromkeys(self.fingers, self.open_closure))
            present = closures(self.read(K.HAND_STATE), self.fingers)
            if all(c <= self.open_closure + 0.03 for c in present.values()):
                approach = self.read(K.GRASP_APPROACH)
                if approach is not None:
                    self.motion = cell.arm.move_to(approach, self.p.speed_mm_s)
                self.phase = "return"
            return Status.RUNNING
        if self.phase == "return":
            if self.motion is not None and self.motion.error is not None:
                return self.fail(f"arm move failed: {self.motion.error}")
            if self.motion is None or self.motion.done():
                self.phase, self.frames = "look", 0
            return Status.RUNNING
        if self.phase == "look":
            if new_frame:
                self.frames += 1
            if self.frames < self.p.settle_frames:
                return Status.RUNNING
            obj, hand = self.read(K.OBJECT_OBS), self.read(K.HAND_OBS)
            if obj is None or hand is None or hand.mean_centroid_px is None:
                return self.fail("object not seen: cannot centre on it" if self.first else
                                 "object not seen again after opening: cannot regrasp")
            offset_px = obj.centroid_px[0] - hand.mean_centroid_px[0]
            shift = along_mm(frame, obj, offset_px) if self.p.centre and frame is not None else 0.0
            self.shift_mm = correction_mm(shift, self.p.max_shift_mm, self.p.min_shift_mm)
            across = self._across_mm(frame, obj) if self.p.centre and self.p.across else None
            self.shift_y_mm = (correction_mm(across, self.p.max_shift_mm, self.p.min_shift_mm)
                               if across is not None else 0.0)
            if self.shift_mm or self.shift_y_mm:
                arm = self.read(K.ARM_STATE)
                pose = arm.pose if arm is not None else cell.arm.pose()
                self.motion = cell.arm.move_to(shifted_pose(pose, self.shift_mm, self.shift_y_mm), self.p.speed_mm_s)
                self.phase = "shift"
                return Status.RUNNING
            return self._done(offset_px, across)
        if self.phase == "shift":
            if self.motion is not None and self.motion.error is not None:
                return self.fail(f"arm move failed: {self.motion.error}")
            if self.motion is None or self.motion.done():
                obj, hand = self.read(K.OBJECT_OBS), self.read(K.HAND_OBS)
                off = (obj.centroid_px[0] - hand.mean_centroid_px[0]
                       if obj is not None and hand is not None and hand.mean_centroid_px is not None else math.nan)
                across = (self._across_mm(frame, obj) if obj is not None and self.p.centre and self.p.across
                          else None)
                return self._done(off, across)
            return Status.RUNNING
        return self.fail(f"unknown regrasp phase {self.phase}")

    def _across_mm(self, frame, obj) -> float | None:
        """The object's centre across the fingers (hand y, mm) from its top cap's depth points;
        None without a mount or depth."""
        if self.mount is None or frame is None:
            return None
        return across_centre_mm(frame, obj, self.mount, self.p.cap_share)

    def _done(self, offset_px: float, across_mm: float | None = None) -> Status:
        where = {"shift_mm": round(self.shift_mm, 2), "shift_y_mm": round(self.shift_y_mm, 2),
                 "offset_px": round(offset_px, 1) if math.isfinite(offset_px) else None,
                 "offset_y_mm": round(across_mm, 1) if across_mm is not None else None,
                 "across": "centred" if across_mm is not None else
                 ("off" if not (self.p.centre and self.p.across) else "no camera_in_hand mount or depth")}
        if self.first:
            self.emit("centred", f"centred on the item before the first grasp: moved {self.shift_mm:.1f} mm "
                      f"along the closing axis, {self.shift_y_mm:.1f} mm across", snapshot=True, **where)
            return Status.SUCCESS
        count = int(self.read(K.REGRASP_COUNT) or 0) + 1
        self.write(K.REGRASP_COUNT, count)
        self.write(K.REGRASP_REQUEST, "")
        if self.dropped:
            self.write(K.ITEM_DROPPED, "")
            if self.left_on_table:
                self.emit("left_behind", f"the item never rose more than {self.risen_mm:.1f} mm: the fingers "
                          f"slid up over it and left it on the table, regrasping after {self.dropped}",
                          snapshot=False, risen_mm=round(self.risen_mm, 1))
            else:
                self.emit("recovered_from_drop", f"recovered from a drop (recover_drops): regrasping after "
                          f"{self.dropped}", snapshot=False)
        self.emit("regrasp", f"regrasp {count}/{self.p.max_regrasps}: {self.reason}", snapshot=True,
                  count=count, **where)
        return Status.SUCCESS

    def cancel(self) -> None:
        if getattr(self, "motion", None) is not None:
            self.motion.cancel()
