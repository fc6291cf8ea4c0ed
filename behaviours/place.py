"""`place`: carry the object above its place pose and lower it there."""

from __future__ import annotations

from py_trees.common import Status

from vfgrasp_bt.paths import Waypoint
from vfgrasp_bt.types import Pose

from .base import AsyncAction, Param


class Place(AsyncAction):
    """Move above the place pose, then lower slowly onto it (the hand keeps its grip; `release`
    opens it). Fails on an arm error or a timeout."""

    tag = "place"
    params = (
        Param("to", Pose, doc="where the object is set down {x_mm, y_mm, z_mm, r_deg} (z: grasp height)"),
        Param("above_mm", float, 30.0, "mm", (0.0, 300.0), "approach from this far above the place pose"),
        Param("speed_mm_s", float, 120.0, "mm/s", (1.0, 1000.0), "speed to the approach point"),
        Param("lower_speed_mm_s", float, 40.0, "mm/s", (1.0, 500.0), "speed of the final descent"),
        Param("accel_mm_s2", float, 0.0, "mm/s^2", (0.0, 20000.0), "acceleration (0: the arm's default)"),
        Param("timeout_s", float, 30.0, "s", (0.1, 600.0), "fail when not placed by then"),
    )
    uses = ("arm",)

    def start(self) -> Status | None:
        to = self.p.to
        self.legs = [Waypoint(to.offset(dz_mm=self.p.above_mm), self.p.speed_mm_s, self.p.accel_mm_s2),
                     Waypoint(to, self.p.lower_speed_mm_s, self.p.accel_mm_s2)]
        if self.p.above_mm <= 0:
            self.legs = self.legs[1:]
        self.leg = -1
        self.motion = None
        self._next()
        return None

    def _next(self) -> bool:
        self.leg += 1
        if self.leg >= len(self.legs):
            self.motion = None
            return False
        w = self.legs[self.leg]
        self.motion = self.require_cell().arm.move_to(w.pose, w.speed_mm_s, w.accel_mm_s2 or None)
        self.feedback_message = "placing: " + ("above the place" if self.leg < len(self.legs) - 1 else "down")
        return True

    def poll(self) -> Status:
        assert self.motion is not None
        if self.motion.error is not None:
            return self.fail(f"arm move failed: {self.motion.error}")
        if self.motion.done() and not self._next():
            self.emit("placed", f"set down at {self.p.to}")
            return Status.SUCCESS
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"not placed within {self.p.timeout_s:g} s")
        return Status.RUNNING

    def cancel(self) -> None:
        if self.motion is not None:
            self.motion.cancel()
