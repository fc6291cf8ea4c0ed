"""`wait`: let time pass on the cell clock (settling, operator pauses)."""

from __future__ import annotations

from py_trees.common import Status

from behaviours.base import AsyncAction, Param


class Wait(AsyncAction):
    """Succeed after a duration on the cell's clock."""

    tag = "wait"
    params = (Param("duration_s", float, 0.5, "s", (0.0, 600.0), "how long to wait"),)

    def start(self) -> Status | None:
        return None

    def poll(self) -> Status:
        return Status.SUCCESS if self.elapsed_s() >= self.p.duration_s else Status.RUNNING
