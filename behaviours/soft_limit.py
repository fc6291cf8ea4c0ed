"""`soft_limit`: end the attempt when a refused stiffness probe says the item is too soft to carry.

A probe whose straight-line fit was refused still pressed the item: the force it reached over the
deformation it caused is a secant stiffness. When the force that carries the item's estimated
mass would, at that stiffness, compress it past the allowance (`vfgrasp_bt.core.hold.
too_soft_to_carry`), no grip carries it and spares it. A visual squeeze would close on until an
index fires, and on a very soft item (a gel, a dough) that is a crush: placed before the squeeze
in a recipe's fallback, this stage fails instead and marks the item (`/grasp/grip_exhausted`) so
that `regrasp` does not press it again. With an accepted estimate, or none, it succeeds at once.
"""

from __future__ import annotations

from py_trees.common import Status

from behaviours.base import Param, VfBehaviour
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.hold import CARRY_SPARE_PARAMS, HoldRules, too_soft_to_carry


class SoftLimit(VfBehaviour):
    """Fail, marking the item as one no allowed grip carries, when a refused probe's secant
    stiffness says that carrying it compresses it past the allowance; succeed otherwise."""

    tag = "soft_limit"
    params = (
        *CARRY_SPARE_PARAMS,
        Param("min_deformation_mm", float, 0.2, "mm", (0.0, 50.0),
              "judge only a probe that compressed the item this much (less says nothing of its softness)"),
    )
    optional_reads = (K.STIFFNESS,)
    writes = (K.GRIP_EXHAUSTED,)

    def update(self) -> Status:
        estimate = self.read(K.STIFFNESS)
        why = too_soft_to_carry(estimate, HoldRules.from_params(self.p.as_dict()), self.p.min_deformation_mm)
        if why:
            self.write(K.GRIP_EXHAUSTED, why)
            return self.fail(why)
        self.feedback_message = ("no refused probe to judge" if estimate is None or not estimate.refused
                                 else "the refused probe does not say it is too soft to carry")
        return Status.SUCCESS
