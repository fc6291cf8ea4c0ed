"""Hold planning: the grip force per finger that carries an item and spares it. Pure.

From an accepted stiffness estimate, F* per finger such that 2 mu F* carries the item's weight
and the lift's acceleration (with a safety factor) while the predicted deformation F*/k stays
under the allowance (`vfgrasp_bt.core.stiffness.choose_hold_force`), never above the hand's limit
nor, for an item the probe saw move in the grip, a share of that force (pressing harder moves it
on, out of the grip). `hold_plan` gathers the choice's inputs, `choose_or_explain` makes it;
`hold_target` is `force_hold`'s whole policy: a given target, the plan, and what to hold without
a usable estimate (`fallback`) or when nothing both carries and spares (`infeasible`).

A refused probe still says something: the force it pressed the item with (`probe_peak_n`), which
the item is known to take (the probe stops at limits chosen not to damage it), and the slope of
its curve (`refused_slope_n_per_mm`), which sizes the servo's gain though it classifies nothing.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vfgrasp_bt.core import stiffness as S
from vfgrasp_bt.core.params import FromParams, Param
from vfgrasp_bt.core.stiffness_probe import StiffnessEstimate

CARRY_SPARE_PARAMS = (
    Param("allowed_strain", float, 0.06, "1", (0.001, 0.9), "allowed compression / width at the hold force"),
    Param("allowed_deformation_mm", float, 0.0, "mm", (0.0, 100.0),
          "allowed compression in mm (0: from allowed_strain only; else the tighter of the two)"),
    Param("friction", float, 0.3, "1", (0.01, 3.0), "friction coefficient assumed between pads and product"),
    Param("accel_m_s2", float, 8.0, "m/s^2", (0.0, 100.0), "largest lift acceleration to carry the object through"),
    Param("safety", float, 1.5, "1", (1.0, 10.0), "factor on the weight and inertia to carry"),
    Param("mass_g", float, 0.0, "g", (0.0, 5000.0), "object mass (0: estimated from its size)"),
    Param("density_g_cm3", float, 1.0, "g/cm^3", (0.01, 10.0),
          "density that turns the measured volume into the mass to carry, when mass_g is 0 (water's, 1.0, "
          "over-estimates porous foods several times: bread and cake are 0.2-0.5)"),
    Param("min_force_n", float, 0.4, "N", (0.0, 50.0), "least hold force (force-sensing resolution)"),
)
"""What a hold force must do, carry the item and spare it: the parameters of `hold_feasible` and `force_hold`."""

HOLD_CHOICE_PARAMS = (
    *CARRY_SPARE_PARAMS,
    Param("max_force_n", float, 12.0, "N", (0.1, 100.0), "most force the hand may apply per finger"),
    Param("yield_share", float, 0.8, "1", (0.05, 1.0),
          "hold at most this share of the force at which the probe saw the item give way (a rigid start "
          "that then yielded or moved in the grip: pressing harder squeezes it out or breaks it)"),
)
"""How `force_hold` chooses a hold force: CARRY_SPARE_PARAMS and its limits."""


@dataclass(frozen=True)
class HoldRules(FromParams):
    """The values of CARRY_SPARE_PARAMS and, for a limited hold, HOLD_CHOICE_PARAMS' limits: without
    them (`hold_feasible`) no hand limit applies and the probe's yield force does not cap the hold."""

    allowed_strain: float
    allowed_deformation_mm: float
    friction: float
    accel_m_s2: float
    safety: float
    mass_g: float
    density_g_cm3: float
    min_force_n: float
    max_force_n: float = math.inf
    yield_share: float | None = None


    def mass_for(self, estimate: StiffnessEstimate | None) -> float:
        """The mass to carry (g): `mass_g` when given, else the estimate's (its volume at water's
        density) at `density_g_cm3` (0: unknown)."""
        if self.mass_g:
            return self.mass_g
        return float(estimate.mass_g or 0.0) * self.density_g_cm3 if estimate is not None else 0.0

    def carry_n(self, mass_g: float) -> float:
        """The least force per finger that carries `mass_g` (`stiffness.carry_force_n`)."""
        return S.carry_force_n(mass_g / 1000.0, self.friction, self.accel_m_s2, self.safety, self.min_force_n)


@dataclass(frozen=True)
class HoldPlan:
    """A stiffness estimate's hold: the allowance it was chosen under and the most force per finger
    (`limit_n`: the hand, or below where the probe saw the item move) it may use."""

    stiffness_n_per_mm: float
    allowed_mm: float
    mass_g: float
    limit_n: float

    def choose(self, rules: HoldRules) -> S.HoldForce:
        """The gentlest force that carries and spares (`S.choose_hold_force`); raises
        NoFeasibleForce saying which bound is in the way."""
        return S.choose_hold_force(self.stiffness_n_per_mm, self.allowed_mm, self.mass_g / 1000.0, rules.friction,
                                   rules.accel_m_s2, rules.safety, self.limit_n, rules.min_force_n)

    def gentlest(self, rules: HoldRules) -> S.HoldForce:
        """The most force the deformation allowance (and `limit_n`) permits."""
        return S.gentlest_hold(self.stiffness_n_per_mm, self.allowed_mm, self.limit_n, rules.min_force_n)


def allowed_mm(rules: HoldRules, width_mm: float) -> float:
    """The compression a hold may cause (mm): `allowed_strain` of the width, or `allowed_deformation_mm`
    when it is set and tighter (or the width unknown); 0: neither known."""
    allowed = rules.allowed_strain * width_mm if width_mm > 0 else 0.0
    if rules.allowed_deformation_mm > 0:
        allowed = min(allowed, rules.allowed_deformation_mm) if allowed > 0 else rules.allowed_deformation_mm
    return allowed


def hold_plan(estimate: StiffnessEstimate, rules: HoldRules, wedges: bool = True) -> HoldPlan:
    """The hold choice's inputs from an accepted stiffness estimate; ValueError naming what is
    missing (width or mass unknown). `wedges`: the pads met the item low (see `PresentGrip.met_low`)."""
    allowed = allowed_mm(rules, float(estimate.width_mm or 0.0))
    if allowed <= 0:
        raise ValueError("no force target: the object's width is unknown; set allowed_deformation_mm")
    mass_g = rules.mass_for(estimate)
    if mass_g <= 0:
        raise ValueError("no force target: the object's mass is unknown; set mass_g")
    # an item the probe saw move in the grip where the pads met it low (a rigid item riding up between
    # converging pads) is held below that force: pressing harder moves it on, out of the grip. Met
    # higher up, a finger travelling past contact pushed the item along: no cap
    limit_n, gave = rules.max_force_n, estimate.yield_force_n
    if gave and rules.yield_share is not None and wedges:
        limit_n = min(limit_n, max(rules.min_force_n, rules.yield_share * float(gave)))
    return HoldPlan(float(estimate.stiffness_n_per_mm or 0.0), allowed, mass_g, limit_n)


def choose_or_explain(plan: HoldPlan, estimate: StiffnessEstimate, rules: HoldRules) -> S.HoldForce:
    """`plan.choose`, with a refusal that names the probe's yield force when that is what limits."""
    try:
        return plan.choose(rules)
    except S.NoFeasibleForce as e:
        hand_clause = f"the hand can give at most {plan.limit_n:.2f} N"
        if math.isfinite(plan.limit_n) and plan.limit_n < rules.max_force_n and str(e).endswith(hand_clause):
            gave = float(estimate.yield_force_n or 0.0)
            raise S.NoFeasibleForce(f"{str(e)[:-len(hand_clause)]}the probe saw the item move in the grip "
                                    f"at {gave:.2f} N: it is held at most {plan.limit_n:.2f} N "
                                    f"({rules.yield_share:g} of that)") from None
        raise


def probe_peak_n(estimate: StiffnessEstimate | None, grip_force: str = "each") -> float | None:
    """The largest mean pad force a (refused) stiffness probe recorded, or None without a curve;
    with `grip_force` "max", its largest single-pad reading where recorded (the measure a servo on
    the larger reading compares: a finger touching the item off its sensing pad reads low).

    The probe stops at its force or strain limit, both chosen so it cannot damage the product, so
    this is a force the item has been seen to take."""
    if estimate is None:
        return None
    if grip_force == "max" and estimate.peak_pad_n:
        return float(estimate.peak_pad_n)
    forces = [float(row[1]) for row in estimate.curve if len(row) >= 2]
    return max(forces) if forces else None


def refused_slope_n_per_mm(estimate: StiffnessEstimate | None) -> float | None:
    """The least-squares slope (N per mm of the probe's deformation) over a refused probe's fitted
    samples; None when it was not refused, has fewer than three of them or its force did not rise."""
    if estimate is None or not estimate.refused:
        return None
    rows = [r for r in estimate.curve if len(r) >= 3 and r[2]]
    if len(rows) < 3:
        return None
    d = np.array([float(r[0]) for r in rows])
    f = np.array([float(r[1]) for r in rows])
    if np.ptp(d) <= 0:
        return None
    slope = float(np.polyfit(d, f, 1)[0])
    return slope if slope > 0 else None


def too_soft_to_carry(estimate: StiffnessEstimate | None, rules: HoldRules, min_deformation_mm: float = 0.2) -> str:
    """Why a refused stiffness probe says that no grip carries the item and spares it ('' when it
    does not say so). Its straight-line fit was refused, but its curve still gives a secant
    stiffness: the force it reached over the deformation it caused. When the force that carries the
    estimated mass, at that stiffness, would compress the item past the allowance, no hold is
    feasible: a very soft item (a gel, a dough) the probe pressed to its strain limit with a
    fraction of that force. The deformation is the fingers' travel, or where the image measured it
    the pads' gap closing, when less: travel past that moved the item (it slid or rolled in the
    grip), it did not compress it. Needs the probe to have deformed the item `min_deformation_mm`."""
    if estimate is None or not estimate.refused:
        return ""
    rows = [(float(r[0]), float(r[1])) for r in estimate.curve if len(r) >= 2]
    if not rows:
        return ""
    d_mm, f_n = max(rows)
    if estimate.gap_closed_mm is not None:
        d_mm = min(d_mm, float(estimate.gap_closed_mm))
    allowed = allowed_mm(rules, float(estimate.width_mm or 0.0))
    mass_g = rules.mass_for(estimate)
    if d_mm < min_deformation_mm or f_n <= 0 or allowed <= 0 or mass_g <= 0:
        return ""
    carry = rules.carry_n(mass_g)
    predicted = carry * d_mm / f_n
    if predicted <= allowed:
        return ""
    return (f"too soft to carry: the probe compressed it {d_mm:.1f} mm at {f_n:.2f} N; carrying ~{mass_g:.0f} g "
            f"needs {carry:.2f} N per finger, which would compress it ~{predicted:.1f} mm, over the allowed "
            f"{allowed:.1f} mm")


# force_hold's target --------------------------------------------------------------------------
@dataclass(frozen=True)
class TargetPolicy(FromParams):
    """How `force_hold` picks its target: `target_n` when positive, else from the estimate; without a
    usable one the `fallback` (fail, present, carry); when no force carries and spares, `infeasible`
    (fail, spare, present); `grip_force` (each, max) says which probe reading a servo compares."""

    target_n: float
    fallback: str
    infeasible: str
    grip_force: str



@dataclass(frozen=True)
class PresentGrip:
    """The grip the stage before left: the target of a force servo that handed over to this one
    (None: none did), the least pad force measured now, whether a squeeze ended on its grasp index
    (it watched the deformation itself), and whether the pads met the item low (an approach's
    pre-shape; unknown counts as low): converging pads under a low item's equator wedge a rigid one
    up, so the force at which the probe saw it move caps the hold."""

    handed_target_n: float | None = None
    least_n: float = 0.0
    squeezed: bool = False
    met_low: bool = True


@dataclass(frozen=True)
class Notice:
    """A decision for the run record: its kind, message and values."""

    kind: str
    message: str
    values: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class HoldTarget:
    """The force per finger to hold, the most a slip may raise it to, and how it was chosen."""

    target_n: float
    max_n: float
    notices: tuple[Notice, ...] = ()


def hold_target(estimate: StiffnessEstimate | None, rules: HoldRules, policy: TargetPolicy,
                grip: PresentGrip) -> HoldTarget:
    """`force_hold`'s target and the most a slip may raise it to (`rise_ceiling`; a given target is
    fixed); raises NoFeasibleForce (infeasible: fail) or ValueError (no target) saying why."""
    if policy.target_n > 0:
        target = min(policy.target_n, rules.max_force_n)
        return HoldTarget(target, target)
    chosen = _start_target(estimate, rules, policy, grip)
    ceiling = rise_ceiling(estimate, rules, grip)
    return dataclasses.replace(chosen, max_n=max(chosen.target_n, ceiling))


def rise_ceiling(estimate: StiffnessEstimate | None, rules: HoldRules, grip: PresentGrip) -> float:
    """The most a slip may raise a hold to: the force the deformation allowance permits where the probe
    measured the item's stiffness (from a hard item's lower bound on k, a lower bound on that force),
    else from a refused probe's slope; never below a grip a squeeze decided on its grasp index (it
    watched the deformation itself), never past `max_force_n` (nor the share of the force at which
    the probe saw the item move in the grip, `hold_plan`). Without any measure of the item: `max_force_n`."""
    present = max(grip.least_n, grip.handed_target_n or 0.0) if grip.squeezed else 0.0
    if estimate is not None and not estimate.refused and estimate.stiffness_n_per_mm:
        try:
            plan = hold_plan(estimate, rules, grip.met_low)
        except ValueError:
            return rules.max_force_n
        return min(rules.max_force_n, max(plan.gentlest(rules).deform_max_n, present))
    slope = refused_slope_n_per_mm(estimate)
    allowed = allowed_mm(rules, float(estimate.width_mm or 0.0)) if estimate is not None else 0.0
    if slope is None or allowed <= 0:
        return rules.max_force_n
    return min(rules.max_force_n, max(slope * allowed, present, rules.min_force_n))


def _start_target(estimate: StiffnessEstimate | None, rules: HoldRules, policy: TargetPolicy,
                  grip: PresentGrip) -> HoldTarget:
    """Where the hold starts: from the estimate, or the `fallback` without a usable one."""
    if estimate is None or estimate.refused or not estimate.stiffness_n_per_mm:
        return _fallback_target(estimate, rules, policy, grip)
    plan = hold_plan(estimate, rules, grip.met_low)
    notices: list[Notice] = []
    try:
        hold = choose_or_explain(plan, estimate, rules)
    except S.NoFeasibleForce as e:
        if policy.infeasible == "fail":
            raise
        gentlest = plan.gentlest(rules)
        if policy.infeasible == "present":
            # the stiffness cannot choose: hold what the stage before established. A squeeze that
            # ended on its grasp index watched the deformation itself: its grip stands (the limit is
            # F / k extrapolated from the probe's k, which may be well below the item's); without
            # one, the limit caps the present grip
            deform_max = gentlest.deform_max_n
            cap = None if grip.squeezed else max(rules.min_force_n, deform_max)
            present = _present_target(estimate, rules, policy, grip, f"{e}", cap_n=cap)
            if present is None:
                target = gentlest.force_n
                return HoldTarget(target, target, (Notice(
                    "force_infeasible", f"{e}; no grip to hold: holding at {target:.2f} N",
                    {"target_n": round(target, 3)}),))
            return present
        # the product comes first: hold at the most the deformation allows, and say so
        hold = gentlest
        notices.append(Notice("force_infeasible", f"{e}; holding at {hold.force_n:.2f} N",
                              {"target_n": round(hold.force_n, 3)}))
    carry = ("carrying needs more" if math.isnan(hold.carry_min_n)
             else f"carry needs {hold.carry_min_n:.2f} N")
    notices.append(Notice("force_target", f"{hold.force_n:.2f} N per finger ({carry}, deformation allows "
                                          f"{hold.deform_max_n:.2f} N)",
                          {"target_n": round(hold.force_n, 3),
                           "carry_min_n": None if math.isnan(hold.carry_min_n) else round(hold.carry_min_n, 3),
                           "deform_max_n": round(hold.deform_max_n, 3),
                           "predicted_deformation_mm": round(hold.predicted_deformation_mm, 3)}))
    return HoldTarget(hold.force_n, hold.force_n, tuple(notices))


def _present_target(estimate: StiffnessEstimate | None, rules: HoldRules, policy: TargetPolicy, grip: PresentGrip,
                    why: str, cap_n: float | None = None) -> HoldTarget | None:
    """The present grip as the target: a servo's that ran just before, or the measured force
    (raised towards carrying the estimated mass, never past the probe's force), at most `cap_n`;
    None when there is no grip to hold."""
    cap = rules.max_force_n if cap_n is None else min(cap_n, rules.max_force_n)
    capped = f", capped at {cap:.2f} N" if cap_n is not None else ""
    if grip.handed_target_n is not None:
        # a servo ran just before (e.g. the pre-lift hold): its target is the present grip, the
        # measured force only fluctuates around it
        target = min(grip.handed_target_n, cap)
        return HoldTarget(target, target, (Notice(
            "force_target", f"{target:.2f} N per finger: the grip held just before ({why})",
            {"target_n": round(target, 3)}),))
    present = grip.least_n
    if present < rules.min_force_n:
        return None
    target = min(present, cap)
    note = ""
    probed = probe_peak_n(estimate, policy.grip_force)
    mass_g = rules.mass_for(estimate)
    if mass_g > 0 and probed is not None:
        # a squeeze that stopped early (a rigid item's hand stalls at once) may leave less than
        # carrying needs: raise it towards the carry force, but never past what the probe
        # pressed the item with (the item is known to take that)
        carry = rules.carry_n(mass_g)
        raised = min(carry, probed, cap)
        if raised > target:
            note = (f", raised to {raised:.2f} N (carrying ~{mass_g:.0f} g needs {carry:.2f} N; the "
                    f"probe pressed it with {probed:.2f} N)")
            target = raised
    return HoldTarget(target, target, (Notice(
        "force_target", f"{target:.2f} N per finger: the present grip{note}{capped} ({why})",
        {"target_n": round(target, 3), "present_n": round(present, 3)}),))


def _fallback_target(estimate: StiffnessEstimate | None, rules: HoldRules, policy: TargetPolicy,
                     grip: PresentGrip) -> HoldTarget:
    """Without a usable stiffness estimate: the `fallback` choice."""
    reason = estimate.refused if estimate is not None else "no stiffness estimate on the blackboard"
    why = f"no stiffness: {reason}"
    if policy.fallback == "present":
        present = _present_target(estimate, rules, policy, grip, why)
        if present is not None:
            return present
    mass_g = rules.mass_for(estimate)
    if policy.fallback in ("present", "carry") and mass_g > 0:
        # no stiffness: the least force that carries the estimated mass, within the hand limit...
        carry = rules.carry_n(mass_g)
        target = min(carry, rules.max_force_n)
        # ...but never more than a refused probe pressed the item: nothing says it takes more (a
        # light, porous item's size-based mass can be several times its real one)
        probed = probe_peak_n(estimate, policy.grip_force)
        note = ""
        if probed is not None and probed < target:
            target = max(probed, min(rules.min_force_n, target))
            note = f", capped at the {probed:.2f} N the probe pressed it with"
        return HoldTarget(target, target, (Notice(
            "force_target", f"{target:.2f} N per finger: carries ~{mass_g:.0f} g{note} ({why})",
            {"target_n": round(target, 3), "carry_min_n": round(carry, 3),
             "probe_peak_n": None if probed is None else round(probed, 3)}),))
    raise ValueError(f"no force target: give target_n or estimate the stiffness first ({reason})")
