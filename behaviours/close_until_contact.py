"""`close_until_contact`: close both fingers, stopping each one at its own visual contact."""

from __future__ import annotations

from py_trees.common import Status

from behaviours._common import closures, fmt_closures, settings_of
from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.camera_mount import camera_in_hand_of
from vfgrasp_bt.core.perception.touch import TouchSettings, TouchWatch
from vfgrasp_bt.core.perception.turn import TurnTracker
from vfgrasp_bt.core.types import PerFinger


class CloseUntilContact(AsyncAction):
    """Close both fingers at a set speed; each finger stops where its contour first overlaps the
    object's by more than a threshold (the method's contact detection), so the first finger to touch
    does not push the object into the other. An eye-in-hand view overlaps finger and object before
    they touch, so the overlap must be confirmed: by the finger stalling, or (with a force source
    and `contact_force_n` set) by the finger's measured contact force, which also confirms soft,
    light or round items that give way or roll instead of stalling the finger. The force also
    confirms the second finger when it presses the item off its own sensing pad: the item is pushed
    into the finger already stopped at contact, whose force rises by `contact_force_n` (the item is
    held between the two). Without a force source the same push shows in the joints: the finger
    stopped at contact is pushed back open (`pushback_closure`). Fails on a timeout, or when a
    finger reaches the closure limit without contact. With `rotation_deg` set, the item's turn is
    watched while the fingers close (an off-centre item pivots about the first finger to touch it
    while the other closes on it): past the limit a regrasp is requested and the stage fails, as the
    squeeze's own turn watch does."""

    tag = "close_until_contact"
    params = (
        Param("speed", float, 0.25, "1/s", (0.01, 2.0), "closing speed (closure per second)"),
        Param("overlap_px", float, 0.0, "px", (0.0, None),
              "overlap counted as contact (0: the perception setting contact_threshold_px)"),
        Param("stall_frames", int, 3, "1", (0, 30),
              "the finger must also have stopped closing over this many frames (0: vision only, the "
              "paper's rule; an eye-in-hand view overlaps finger and object before they touch)"),
        Param("stall_closure", float, 0.004, "1", (0.0, 0.1), "closure change over stall_frames counted as stopped"),
        Param("contact_force_n", float, 0.0, "N", (0.0, 50.0),
              "a finger whose measured force reaches this (with the overlap) is in contact even if it has "
              "not stalled (0: off; needs the cell's force source; set it above the source's noise)"),
        Param("pushback_closure", float, 0.01, "1", (0.0, 0.1),
              "a finger stopped at contact and pushed back open by more than this confirms the other "
              "finger's overlap: it is pressing the item into the stopped one (a rigid item does not let "
              "it stall, and the stopped finger, holding only its position, gives way; a soft item's "
              "spring-back opens a stopped finger by about half the default; 0: off)"),
        Param("force_frames", int, 2, "1", (1, 30),
              "frames in a row the force must stay at contact_force_n (a bump that pushes the item away "
              "is not a contact)"),
        Param("rotation_deg", float, 0.0, "deg", (0.0, 90.0),
              "request a regrasp when the item turns more than this while the fingers close (0: off; "
              "measured from its tracked texture in the hand frame: needs the cell's camera_in_hand mount)"),
        Param("max_lead", float, 0.0, "1", (0.0, 0.5),
              "the command leads a finger's present closure by at most this (0: no cap): a finger held back "
              "(a fingertip dragging on the table) would spring forward by the whole lead once free and strike "
              "the item, several times the hold's force on a rigid one"),
        Param("max_closure", float, 0.95, "1", (0.05, 1.0), "closure at which a finger gives up"),
        Param("timeout_s", float, 8.0, "s", (0.1, 120.0), "fail when not both in contact by then"),
    )
    reads = (K.HAND_STATE, K.CONTACT, K.OBJECT_MODEL)
    optional_reads = (K.PERCEPTION_SETTINGS, K.ARM_STATE, K.CAMERA_FRAME, K.FORCE_N, K.OBSERVATION)
    writes = (K.CONTACT_CLOSURE, K.GRASP_APPROACH, K.REGRASP_REQUEST)
    uses = ("hand",)

    def start(self) -> Status | None:
        self.fingers = tuple(self.require_cell().hand.fingers)
        start_closure = closures(self.read(K.HAND_STATE), self.fingers)
        self.start_t = self.now()
        self.last_index: int | None = None
        settings = TouchSettings(self.p.overlap_px or settings_of(self).contact_threshold_px, self.p.stall_frames,
                                 self.p.stall_closure, self.p.contact_force_n, self.p.pushback_closure,
                                 self.p.force_frames)
        self.watch = TouchWatch(settings, start_closure)
        arm = self.read(K.ARM_STATE)
        if arm is not None:
            self.write(K.GRASP_APPROACH, arm.pose)
        self.turn: TurnTracker | None = None
        self.mount = None
        if self.p.rotation_deg > 0:
            self.mount = camera_in_hand_of(self.require_cell().config)
            if self.mount is None:
                return self.fail("rotation_deg needs the cell config's camera_in_hand mount (the turn is "
                                 "measured in the hand frame)")
        self.feedback_message = f"closing from {fmt_closures(start_closure)}"
        return None

    def poll(self) -> Status:
        present = closures(self.read(K.HAND_STATE), self.fingers)
        frame = self.read(K.CAMERA_FRAME)
        new_frame = frame is not None and frame.index != self.last_index
        forces = self.read(K.FORCE_N) if self.p.contact_force_n > 0 else None
        if new_frame:
            self.last_index = frame.index
            self.watch.new_frame(present, forces)
        for t in self.watch.confirm(self.read(K.CONTACT), present, forces):
            extra = {"force_n": round(t.force_n, 3)} if t.force_n is not None else {}
            self.emit("contact", f"{t.finger} finger touches the object", snapshot=True, finger=t.finger,
                      overlap_px=t.overlap_px, closure=round(t.closure, 4), confirmed_by=t.confirmed_by, **extra)
        if new_frame:
            turned = self._turn(frame)
            if turned is not None:
                return turned
        self.require_cell().hand.command(
            self.watch.closing_command(self.now() - self.start_t, self.p.speed, self.p.max_closure, present,
                                       self.p.max_lead))
        touched = self.watch.touched
        if self.watch.all_touched:
            self.write(K.CONTACT_CLOSURE, PerFinger(touched))
            self.feedback_message = f"contact at {fmt_closures(touched)}"
            return Status.SUCCESS
        for f in self.fingers:
            if f not in touched and present[f] >= self.p.max_closure - 0.01:
                return self.fail(f"{f} finger reached closure {present[f]:.2f} (limit "
                                 f"{self.p.max_closure:g}) without contact", finger=f)
        if self.elapsed_s() > self.p.timeout_s:
            missing = ", ".join(f for f in self.fingers if f not in touched)
            return self.fail(f"no contact for {missing} within {self.p.timeout_s:g} s")
        self.feedback_message = f"closing: {fmt_closures(present)}"
        return Status.RUNNING

    def _turn(self, frame) -> Status | None:
        """The turn watch while the fingers close; a failure status past the limit."""
        if self.mount is None:
            return None
        obs = self.read(K.OBSERVATION)
        obj = obs.obj if obs is not None else None
        if self.turn is None:
            if obj is not None:
                self.turn = TurnTracker(self.mount)
                self.turn.start(frame, obj)
            return None
        turned = self.turn.update(frame, obj)
        if abs(turned) <= self.p.rotation_deg:
            return None
        reason = f"object turned {turned:+.1f} deg while the fingers closed on it (limit {self.p.rotation_deg:g} deg)"
        self.write(K.REGRASP_REQUEST, reason)
        self.emit("rotation_detected", reason, snapshot=True, angle_deg=round(turned, 2),
                  threshold_deg=self.p.rotation_deg, rotation_from="tracked")
        return self.fail(reason)

    def cancel(self) -> None:
        hand = self.require_cell().hand
        hand.command(closures(self.read(K.HAND_STATE), tuple(hand.fingers)))
