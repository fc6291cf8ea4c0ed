"""`move`: move the arm to a pose and wait until it arrives."""

from __future__ import annotations

import typing

from py_trees.common import Status

from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core.types import Pose

if typing.TYPE_CHECKING:
    from drivers.protocols import Motion


class Move(AsyncAction):
    """Move the arm in a straight line to a pose; fails on an arm error or a timeout."""

    tag = "move"
    params = (
        Param("to", Pose, doc="target tool pose {x_mm, y_mm, z_mm, r_deg}"),
        Param("speed_mm_s", float, 100.0, "mm/s", (1.0, 1000.0), "linear speed"),
        Param("accel_mm_s2", float, 0.0, "mm/s^2", (0.0, 20000.0), "acceleration (0: the arm's default)"),
        Param("timeout_s", float, 30.0, "s", (0.1, 600.0), "fail when not arrived within this time"),
    )
    uses = ("arm",)
    motion: Motion | None = None

    def start(self) -> Status | None:
        self.motion = None  # if move_to raises there is nothing to cancel
        accel = self.p.accel_mm_s2 or None
        self.motion = self.require_cell().arm.move_to(self.p.to, self.p.speed_mm_s, accel)
        self.feedback_message = f"moving to {self.p.to}"
        return None

    def poll(self) -> Status:
        assert self.motion is not None
        if self.motion.error is not None:
            return self.fail(f"arm move failed: {self.motion.error}")
        if self.motion.done():
            return Status.SUCCESS
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"arm did not arrive within {self.p.timeout_s:g} s")
        return Status.RUNNING

    def cancel(self) -> None:
        if self.motion is not None:
            self.motion.cancel()
