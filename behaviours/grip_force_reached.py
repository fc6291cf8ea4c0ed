"""`grip_force_reached`: a condition that succeeds once the measured grip force reaches a level.

Beside a closing stage in a `parallel` (success_on_one) it caps that stage's force, e.g. a visual
squeeze at the refused stiffness probe's force limit. A cap that low can leave a heavy, slippery item
held too lightly to carry, so a recipe caps a squeeze this way only for items light enough.
"""

from __future__ import annotations

from py_trees.common import Status

from behaviours.base import Param, VfBehaviour
from vfgrasp_bt.core import keys as K


class GripForceReached(VfBehaviour):
    """Succeed once the grip force (the larger or the mean of the fingers' readings) has stayed at
    or above `force_n` for `frames` ticks in a row; RUNNING until then. Fails only when the cell has
    no force source."""

    tag = "grip_force_reached"
    kind = "condition"
    params = (
        Param("force_n", float, 1.0, "N", (0.0, 100.0), "grip force per finger to reach"),
        Param("grip_force", str, "max", doc="the grip as the larger of the fingers' readings (an item held "
              "between two fingers presses both equally; one may touch it off its sensing pad) or their mean",
              choices=("max", "mean")),
        Param("frames", int, 1, "1", (1, 100), "ticks in a row at or above the force"),
    )
    reads = (K.FORCE_N,)
    uses = ("force",)

    def initialise(self) -> None:
        self.count = 0

    def update(self) -> Status:
        if self.require_cell().force is None:
            return self.fail("this cell has no force source (force: in the cell config)")
        forces = [float(v) for v in (self.read(K.FORCE_N) or {}).values()]
        if not forces:
            self.count = 0
            return Status.RUNNING
        grip = max(forces) if self.p.grip_force == "max" else sum(forces) / len(forces)
        self.count = self.count + 1 if grip >= self.p.force_n else 0
        self.feedback_message = f"grip {grip:.2f} / {self.p.force_n:g} N"
        if self.count >= self.p.frames:
            self.emit("grip_force_reached", f"grip {grip:.2f} N reached {self.p.force_n:g} N",
                      grip_n=round(grip, 3), force_n=self.p.force_n)
            return Status.SUCCESS
        return Status.RUNNING
