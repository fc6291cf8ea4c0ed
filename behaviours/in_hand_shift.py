"""`in_hand_shift`: move the held object sideways between the fingertips by differential motion.

One finger advances while the other retreats by the same travel, so the object rolls along with
the pads and the squeeze is unchanged. The motion is written as closure offsets to
`/hand/shift_closure`, which `force_hold` (running beside it in a parallel) adds to its own
command: the force servo keeps the common mode (grip force) while this behaviour sets the
differential mode (object position). The shift is measured from the fingers' closures.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from vfgrasp_bt import keys as K

from ._common import closures
from .base import AsyncAction, Param
from .estimate_stiffness import DEFAULT_TRAVEL_MM_PER_CLOSURE


class InHandShift(AsyncAction):
    """Shift the held object sideways by `distance_mm` (positive: towards the right finger) by
    advancing one finger and retreating the other, while `force_hold` keeps the grip force (the
    move starts once that force has settled);
    succeeds once the measured shift is within the tolerance, fails on a timeout or when no force
    servo is running."""

    tag = "in_hand_shift"
    params = (
        Param("distance_mm", float, 10.0, "mm", (-60.0, 60.0), "sideways move (+ towards the right finger)"),
        Param("speed_mm_s", float, 15.0, "mm/s", (0.5, 200.0), "shift speed"),
        Param("tolerance_mm", float, 0.5, "mm", (0.01, 20.0), "measured shift error counted as arrived"),
        Param("travel_mm_per_closure", float, DEFAULT_TRAVEL_MM_PER_CLOSURE, "mm", (1.0, 1000.0),
              "fingertip travel per unit closure (a property of the hand)"),
        Param("settle_ticks", int, 3, "1", (1, 100), "ticks in a row within tolerance before succeeding"),
        Param("servo_stale_s", float, 0.25, "s", (0.01, 10.0), "fail when force_hold has not run for this long"),
        Param("timeout_s", float, 6.0, "s", (0.1, 120.0), "fail when the shift is not done by then"),
    )
    reads = (K.HAND_STATE,)
    optional_reads = (K.FORCE_SERVO, K.HAND_SHIFT)
    writes = (K.HAND_SHIFT,)
    uses = ("hand",)

    def start(self) -> Status | None:
        self.fingers = tuple(self.require_cell().hand.fingers)
        if len(self.fingers) != 2:
            return self.fail(f"in-hand shift needs two fingers, the hand has {len(self.fingers)}")
        self.start_closure = closures(self.read(K.HAND_STATE), self.fingers)
        self.offset0 = {f: float(v) for f, v in (self.read(K.HAND_SHIFT) or dict.fromkeys(self.fingers, 0.0)).items()}
        self.t0 = self.now()
        self.on_target = 0
        self.feedback_message = f"shifting {self.p.distance_mm:+.1f} mm"
        return None

    def measured_mm(self) -> float:
        """Object displacement towards the right finger: half the difference of the fingers' travel."""
        left, right = self.fingers
        now = closures(self.read(K.HAND_STATE), self.fingers)
        d_left = now[left] - self.start_closure[left]
        d_right = now[right] - self.start_closure[right]
        return 0.5 * (d_left - d_right) * self.p.travel_mm_per_closure

    def poll(self) -> Status:
        now = self.now()
        servo = self.read(K.FORCE_SERVO)
        if servo is None or now - float(servo.get("time_s", -math.inf)) > self.p.servo_stale_s:
            return self.fail("no force servo is running: run in_hand_shift beside force_hold in a parallel")
        if not servo.get("settled", False):
            # start moving only once the grip force is on target
            self.t0 = now
            self.start_closure = closures(self.read(K.HAND_STATE), self.fingers)
            self.feedback_message = "waiting for the grip force to settle"
            if self.elapsed_s() > self.p.timeout_s:
                return self.fail(f"the grip force did not settle within {self.p.timeout_s:g} s")
            return Status.RUNNING
        d = self.p.distance_mm
        commanded = math.copysign(min(abs(d), self.p.speed_mm_s * (now - self.t0)), d)
        dc = commanded / self.p.travel_mm_per_closure
        left, right = self.fingers
        self.write(K.HAND_SHIFT, {left: self.offset0.get(left, 0.0) + dc, right: self.offset0.get(right, 0.0) - dc})
        shift = self.measured_mm()
        arrived = abs(commanded - d) < 1e-9 and abs(shift - d) <= self.p.tolerance_mm
        self.on_target = self.on_target + 1 if arrived else 0
        if self.on_target >= self.p.settle_ticks:
            self.feedback_message = f"shifted {shift:+.2f} mm (asked {d:+.1f} mm)"
            self.emit("shifted", self.feedback_message, distance_mm=d, measured_mm=round(shift, 3))
            return Status.SUCCESS
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"shift reached {shift:+.2f} mm of {d:+.1f} mm within {self.p.timeout_s:g} s",
                             measured_mm=round(shift, 3))
        self.feedback_message = f"shifting: {shift:+.2f} / {d:+.1f} mm"
        return Status.RUNNING

    def cancel(self) -> None:
        # An interrupted shift stops where it is: keep the offset the fingers have reached.
        left, right = self.fingers
        dc = self.measured_mm() / self.p.travel_mm_per_closure
        self.write(K.HAND_SHIFT, {left: self.offset0.get(left, 0.0) + dc, right: self.offset0.get(right, 0.0) - dc})
