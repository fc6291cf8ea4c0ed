"""`in_hand_shift`: move the held object sideways between the fingertips by differential motion.

One finger advances while the other retreats by the same travel, so the object rolls along with
the pads and the squeeze is unchanged. The motion is written as closure offsets to
`/hand/shift_closure`, which `force_hold` (running beside it in a parallel) adds to its own
command: the force servo keeps the common mode (grip force) while this behaviour sets the
differential mode (object position).

The shift is measured in a closed loop (`vfgrasp_bt.core.in_hand`), by default from the image:
the object's centroid along image x (the closing axis) from the principal point of the camera on
the hand, pixels -> mm at the object's median depth, compared with the same when the move
started. Without an image (no `/object/obs` or depth) it falls back to the fingers' closures
times the hand's fingertip travel per unit closure (`vfgrasp calibrate hand`; the default
constant otherwise), which is also the feed-forward gain from millimetres to closure either way.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours._common import closures
from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.calibration import travel_mm_per_closure_for
from vfgrasp_bt.core.in_hand import closure_shift_mm, object_x_mm, shift_offsets, shift_rate_mm_s
from vfgrasp_bt.core.types import PerFinger

MEASURES = ("auto", "vision", "closure")


class InHandShift(AsyncAction):
    """Shift the held object sideways by `distance_mm` (positive: towards the right finger) by
    advancing one finger and retreating the other, while `force_hold` keeps the grip force (the
    move starts once that force has settled); the command follows the measured shift (image, or
    closures) until it is within the tolerance for `settle_ticks` ticks; fails on a timeout, when
    the command reaches `max_travel_mm` without the object following, or when no force servo runs."""

    tag = "in_hand_shift"
    params = (
        Param("distance_mm", float, 10.0, "mm", (-60.0, 60.0), "sideways move (+ towards the right finger)"),
        Param("speed_mm_s", float, 15.0, "mm/s", (0.5, 200.0), "largest commanded shift speed"),
        Param("gain_per_s", float, 4.0, "1/s", (0.1, 100.0),
              "commanded speed per mm of remaining error (slows down near the target)"),
        Param("tolerance_mm", float, 0.5, "mm", (0.01, 20.0), "measured shift error counted as arrived"),
        Param("measure", str, "auto", "", None,
              "how the shift is measured: the image (vision), the closures, or the image when available (auto)",
              choices=MEASURES),
        Param("travel_mm_per_closure", float, 0.0, "mm", (0.0, 1000.0),
              "fingertip travel per unit closure (0: the cell's hand calibration, `vfgrasp calibrate hand`)"),
        Param("max_travel_mm", float, 40.0, "mm", (0.1, 200.0),
              "fail when the commanded shift reaches this without the object arriving"),
        Param("settle_ticks", int, 3, "1", (1, 100), "ticks in a row within tolerance before succeeding"),
        Param("servo_stale_s", float, 0.25, "s", (0.01, 10.0), "fail when force_hold has not run for this long"),
        Param("timeout_s", float, 6.0, "s", (0.1, 120.0), "fail when the shift is not done by then"),
    )
    reads = (K.HAND_STATE,)
    optional_reads = (K.FORCE_SERVO, K.HAND_SHIFT, K.OBJECT_OBS, K.HAND_OBS, K.CAMERA_FRAME)
    writes = (K.HAND_SHIFT,)
    uses = ("hand",)

    def start(self) -> Status | None:
        cell = self.require_cell()
        self.fingers = tuple(cell.hand.fingers)
        if len(self.fingers) != 2:
            return self.fail(f"in-hand shift needs two fingers, the hand has {len(self.fingers)}")
        self.travel_mm, self.travel_from = travel_mm_per_closure_for(cell.config, self.p.travel_mm_per_closure)
        self.offset0 = self.read(K.HAND_SHIFT) or PerFinger(dict.fromkeys(self.fingers, 0.0))
        self.on_target = 0
        self._restart()
        self.feedback_message = f"shifting {self.p.distance_mm:+.1f} mm"
        return None

    def _restart(self) -> None:
        """(Re)take the reference: the closures, the image offset and the time of the move's start."""
        self.t0 = self.t_last = self.now()
        self.cmd_mm = 0.0
        self.start_closure = closures(self.read(K.HAND_STATE), self.fingers)
        self.vision0 = self._vision_offset() if self.p.measure != "closure" else None

    def _vision_offset(self) -> float | None:
        return object_x_mm(self.read(K.CAMERA_FRAME), self.read(K.OBJECT_OBS))

    def closure_mm(self) -> float:
        """Object displacement towards the right finger from the closures: half the fingers' differential travel."""
        now = closures(self.read(K.HAND_STATE), self.fingers)
        return closure_shift_mm(self.start_closure, now, self.fingers, self.travel_mm)

    def measured_mm(self) -> tuple[float | None, str]:
        """The measured shift so far and what measured it (None: the image lost the object)."""
        if self.vision0 is not None:
            now = self._vision_offset()
            return (None if now is None else now - self.vision0), "vision"
        return self.closure_mm(), "closure"

    def _write_command(self) -> None:
        self.write(K.HAND_SHIFT, shift_offsets(self.offset0, self.cmd_mm, self.fingers, self.travel_mm))

    def poll(self) -> Status:
        now = self.now()
        servo = self.read(K.FORCE_SERVO)
        if servo is None or now - servo.time_s > self.p.servo_stale_s:
            return self.fail("no force servo is running: run in_hand_shift beside force_hold in a parallel")
        if not servo.settled:
            # start moving only once the grip force is on target
            self._restart()
            self.feedback_message = "waiting for the grip force to settle"
            if self.elapsed_s() > self.p.timeout_s:
                return self.fail(f"the grip force did not settle within {self.p.timeout_s:g} s")
            return Status.RUNNING
        if self.p.measure == "vision" and self.vision0 is None:
            return self.fail("measure: vision needs the object, both fingers and depth in the image; none at the start")
        d = self.p.distance_mm
        dt, self.t_last = max(0.0, now - self.t_last), now
        shift, by = self.measured_mm()
        if shift is None:
            # the object is not seen this frame: hold the command, keep waiting for it
            self.on_target = 0
            self.feedback_message = f"shifting: object not seen (command {self.cmd_mm:+.2f} mm)"
        else:
            error = d - shift
            if abs(error) <= self.p.tolerance_mm:
                self.on_target += 1
            else:
                self.on_target = 0
                self.cmd_mm += shift_rate_mm_s(error, self.p.gain_per_s, self.p.speed_mm_s) * dt
        if abs(self.cmd_mm) > self.p.max_travel_mm:
            self.cmd_mm = math.copysign(self.p.max_travel_mm, self.cmd_mm)
            self._write_command()
            return self.fail(f"the object did not follow the fingers: commanded {self.cmd_mm:+.1f} mm, measured "
                             f"{_fmt(shift)} of {d:+.1f} mm ({by})", measured_mm=_round(shift))
        self._write_command()
        if self.on_target >= self.p.settle_ticks and shift is not None:
            self.feedback_message = f"shifted {shift:+.2f} mm (asked {d:+.1f} mm, measured by {by})"
            self.emit("shifted", self.feedback_message, distance_mm=d, measured_mm=round(shift, 3), measured_by=by,
                      commanded_mm=round(self.cmd_mm, 3), travel_mm_per_closure=round(self.travel_mm, 3),
                      travel_from=self.travel_from)
            return Status.SUCCESS
        if now - self.t0 > self.p.timeout_s:
            return self.fail(f"shift reached {_fmt(shift)} of {d:+.1f} mm within {self.p.timeout_s:g} s ({by})",
                             measured_mm=_round(shift))
        self.feedback_message = f"shifting: {_fmt(shift)} / {d:+.1f} mm ({by})"
        return Status.RUNNING

    def cancel(self) -> None:
        # An interrupted shift stops where it is: keep the offset the fingers have reached.
        self.cmd_mm = self.closure_mm()
        self._write_command()


def _fmt(shift: float | None) -> str:
    return "?" if shift is None else f"{shift:+.2f} mm"


def _round(shift: float | None) -> float | None:
    return None if shift is None else round(shift, 3)
