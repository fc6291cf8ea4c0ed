"""`hold_feasible`: a condition on the stiffness estimate: does a grip force both carry the item and
spare it?

`force_hold` chooses F* with 2 mu F* >= s m (g + a) and F*/k <= the allowed deformation
(`vfgrasp_bt.core.hold`). When no force fits (e.g. a light porous item whose size-based mass is
several times its real one), holding at the deformation limit extrapolates the probe's straight
line far past the force it pressed with. The hand's limit and the force at which the probe saw a
hard item move are not checked here: a squeeze, which closes on until its indices stop it, would
only press harder. After `estimate_stiffness` in a sequence, this condition fails then, so that a
selector falls back to the visual squeeze (method A watches the deformation itself), and
`force_hold {infeasible: present}` holds what that squeeze reached (capped at the deformation
limit only when no squeeze ended on its grasp index: the limit is F / k extrapolated from the
probe's k).
"""

from __future__ import annotations

from py_trees.common import Status

from behaviours.base import VfBehaviour
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.hold import CARRY_SPARE_PARAMS, HoldRules, hold_plan
from vfgrasp_bt.core.stiffness import NoFeasibleForce


class HoldFeasible(VfBehaviour):
    """Succeed when the accepted stiffness estimate gives a hold force that carries the estimated
    mass and keeps the predicted deformation under the allowance (the choice `force_hold` makes,
    with the same parameters, before its force limits); fail, with the numbers, when none does, or
    when there is no accepted estimate."""

    tag = "hold_feasible"
    kind = "condition"
    params = CARRY_SPARE_PARAMS
    reads = (K.STIFFNESS,)

    def update(self) -> Status:
        estimate = self.read(K.STIFFNESS)
        if estimate is None or estimate.refused or not estimate.stiffness_n_per_mm:
            why = (estimate.refused if estimate is not None else "") or "no stiffness estimate on the blackboard"
            return self.fail(f"no hold force to check: {why}")
        rules = HoldRules.from_params(self.p.as_dict())  # no force limit: a squeeze would press harder
        try:
            hold = hold_plan(estimate, rules).choose(rules)
        except (NoFeasibleForce, ValueError) as e:
            return self.fail(str(e))
        self.feedback_message = (f"{hold.force_n:.2f} N per finger carries it; the deformation allows "
                                 f"{hold.deform_max_n:.2f} N")
        return Status.SUCCESS
