"""`force_hold`: a force servo on the grip, per finger, meant to run beside the lift (a parallel).

The target comes from the stiffness estimate: F* per finger such that 2 mu F* carries the object
under the lift acceleration while the predicted deformation F*/k stays under the allowance
(`vfgrasp_bt.core.stiffness.choose_hold_force`). Each tick a PI law on the force error moves each
finger's closure; its gains are normalised by the plant gain dF/dclosure, which follows from the
object's stiffness in series with the hand's own compliance, so one set of gains fits soft and
hard products. The first tick pre-loads the integral with `feedforward` (0.8) of the error: a
closure step the plant model says reaches most of the target at once (a soft item taken from a
near-empty grip to 2.4 N settled in 0.57 s on the PI alone, 0.17 s with it); not when k is only
a hard item's lower bound (no plant model to size the step on). Closures stay within the contact
closure and `max_closure` (and the runner's limit guard clamps every command).
`/hand/shift_closure` offsets are added for in-hand moves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from py_trees.common import Status

from behaviours._common import closures
from behaviours.base import Param, VfBehaviour
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core import stiffness as S
from vfgrasp_bt.core.calibration import TRAVEL_FALLBACK, hand_calibration_for, travel_mm_per_closure_for

DEFAULT_SERVO_N_PER_CLOSURE = 25.0
"""Plant gain used only when the cell has no hand calibration (say so: run `vfgrasp calibrate hand`)."""


def probe_peak_n(stiffness: dict[str, Any], grip_force: str = "each") -> float | None:
    """The largest mean pad force a (refused) stiffness probe recorded, or None without a curve;
    with `grip_force` "max", its largest single-pad reading where recorded (the measure a servo on
    the larger reading compares: a finger touching the item off its sensing pad reads low).

    The probe stops at its force or strain limit, both chosen so it cannot damage the product, so
    this is a force the item has been seen to take."""
    if grip_force == "max" and stiffness.get("peak_pad_n"):
        return float(stiffness["peak_pad_n"])
    curve = stiffness.get("curve") or []
    forces = [float(row[1]) for row in curve if len(row) >= 2]
    return max(forces) if forces else None


def refused_slope_n_per_mm(stiffness: dict[str, Any]) -> float | None:
    """The least-squares slope (N per mm of the probe's deformation) over a refused probe's fitted
    samples; None when it was not refused, has fewer than three of them or its force did not rise."""
    if not stiffness.get("refused"):
        return None
    rows = [r for r in stiffness.get("curve") or [] if len(r) >= 3 and r[2]]
    if len(rows) < 3:
        return None
    d = np.array([float(r[0]) for r in rows])
    f = np.array([float(r[1]) for r in rows])
    if np.ptp(d) <= 0:
        return None
    slope = float(np.polyfit(d, f, 1)[0])
    return slope if slope > 0 else None


CARRY_SPARE_PARAMS = (
    Param("allowed_strain", float, 0.06, "1", (0.001, 0.9), "allowed compression / width at the hold force"),
    Param("allowed_deformation_mm", float, 0.0, "mm", (0.0, 100.0),
          "allowed compression in mm (0: from allowed_strain only; else the tighter of the two)"),
    Param("friction", float, 0.3, "1", (0.01, 3.0), "friction coefficient assumed between pads and product"),
    Param("accel_m_s2", float, 8.0, "m/s^2", (0.0, 100.0), "largest lift acceleration to carry the object through"),
    Param("safety", float, 1.5, "1", (1.0, 10.0), "factor on the weight and inertia to carry"),
    Param("mass_g", float, 0.0, "g", (0.0, 5000.0), "object mass (0: estimated from its size)"),
    Param("min_force_n", float, 0.4, "N", (0.0, 50.0), "least hold force (force-sensing resolution)"),
)
"""What a hold force must do, carry the item and spare it: shared by `force_hold` and `hold_feasible`."""

HOLD_CHOICE_PARAMS = (
    *CARRY_SPARE_PARAMS,
    Param("max_force_n", float, 12.0, "N", (0.1, 100.0), "most force the hand may apply per finger"),
    Param("yield_share", float, 0.8, "1", (0.05, 1.0),
          "hold at most this share of the force at which the probe saw the item give way (a rigid start "
          "that then yielded or moved in the grip: pressing harder squeezes it out or breaks it)"),
)
"""How `force_hold` chooses a hold force from a stiffness estimate: CARRY_SPARE_PARAMS and its limits."""


@dataclass(frozen=True)
class HoldPlan:
    """A stiffness estimate's hold: the allowance it was chosen under and the most force per finger
    (`limit_n`: the hand, or below where the probe saw the item move) it may use."""

    stiffness_n_per_mm: float
    allowed_mm: float
    mass_g: float
    limit_n: float

    def choose(self, p: Any) -> S.HoldForce:
        """The gentlest force that carries and spares (`S.choose_hold_force`); raises
        NoFeasibleForce saying which bound is in the way."""
        return S.choose_hold_force(self.stiffness_n_per_mm, self.allowed_mm, self.mass_g / 1000.0, p.friction,
                                   p.accel_m_s2, p.safety, self.limit_n, p.min_force_n)

    def gentlest(self, p: Any) -> S.HoldForce:
        """The most force the deformation allowance (and `limit_n`) permits."""
        return S.gentlest_hold(self.stiffness_n_per_mm, self.allowed_mm, self.limit_n, p.min_force_n)


def hold_plan(stiffness: dict[str, Any], p: Any, limited: bool = True) -> HoldPlan:
    """The hold choice's inputs from an accepted stiffness estimate and the HOLD_CHOICE_PARAMS
    values `p` (with `limited` False, only CARRY_SPARE_PARAMS: no force limit); ValueError naming
    what is missing (width or mass unknown)."""
    width = float(stiffness.get("width_mm") or 0.0)
    allowed = p.allowed_strain * width if width > 0 else 0.0
    if p.allowed_deformation_mm > 0:
        allowed = min(allowed, p.allowed_deformation_mm) if allowed > 0 else p.allowed_deformation_mm
    if allowed <= 0:
        raise ValueError("no force target: the object's width is unknown; set allowed_deformation_mm")
    mass_g = p.mass_g or float(stiffness.get("mass_g") or 0.0)
    if mass_g <= 0:
        raise ValueError("no force target: the object's mass is unknown; set mass_g")
    if not limited:
        return HoldPlan(float(stiffness["stiffness_n_per_mm"]), allowed, mass_g, math.inf)
    # an item the probe saw move in the grip (a rigid item riding up between the pads) is held below
    # that force: pressing harder moves it on, out of the grip
    limit_n, gave = p.max_force_n, stiffness.get("yield_force_n")
    if gave:
        limit_n = min(limit_n, max(p.min_force_n, p.yield_share * float(gave)))
    return HoldPlan(float(stiffness["stiffness_n_per_mm"]), allowed, mass_g, limit_n)


def choose_or_explain(plan: HoldPlan, stiffness: dict[str, Any], p: Any) -> S.HoldForce:
    """`plan.choose`, with a refusal that names the probe's yield force when that is what limits."""
    try:
        return plan.choose(p)
    except S.NoFeasibleForce as e:
        hand_clause = f"the hand can give at most {plan.limit_n:.2f} N"
        if math.isfinite(plan.limit_n) and plan.limit_n < p.max_force_n and str(e).endswith(hand_clause):
            gave = float(stiffness.get("yield_force_n") or 0.0)
            raise S.NoFeasibleForce(f"{str(e)[:-len(hand_clause)]}the probe saw the item move in the grip "
                                    f"at {gave:.2f} N: it is held at most {plan.limit_n:.2f} N "
                                    f"({p.yield_share:g} of that)") from None
        raise


class ForceHold(VfBehaviour):
    """Reach and keep a grip force per finger with a PI servo acting on finger closure; the target
    is chosen from the estimated stiffness (or given). Keeps running (for a parallel branch beside
    the lift) unless `duration_s` is set; fails when the force cannot be reached within the hand
    limits (object lost) or no target can be chosen."""

    tag = "force_hold"
    params = (
        Param("target_n", float, 0.0, "N", (0.0, 100.0), "force per finger (0: choose it from the stiffness)"),
        *HOLD_CHOICE_PARAMS,
        Param("current_ma", float, 0.0, "mA", (0.0, 5000.0),
              "motor current limit while holding (0: leave it; the recipe's limits clamp it)"),
        Param("kp", float, 0.3, "1", (0.0, 5.0), "proportional gain, normalised by the plant gain"),
        Param("ki", float, 8.0, "1/s", (0.0, 100.0), "integral gain, normalised by the plant gain"),
        Param("feedforward", float, 0.8, "1", (0.0, 1.0),
              "on the first tick, pre-load the integral with this share of the force error (a step of "
              "share x error / plant gain in closure: the model's answer to the set-point, which the PI "
              "would otherwise build up over several ticks; 0: none)"),
        Param("hand_n_per_closure", float, 0.0, "N", (0.0, 10000.0),
              "the servo's plant gain on a rigid item: pad force per unit commanded closure of one finger "
              "(0: the cell's hand calibration, `vfgrasp calibrate hand`)"),
        Param("travel_mm_per_closure", float, 0.0, "mm", (0.0, 1000.0),
              "fingertip travel per unit closure (0: the cell's hand calibration, `vfgrasp calibrate hand`; "
              "without one a stated default)"),
        Param("tolerance", float, 0.1, "1", (0.001, 1.0), "force error share counted as on target"),
        Param("settle_ticks", int, 3, "1", (1, 100), "ticks in a row on target that count as settled"),
        Param("max_closure", float, 0.98, "1", (0.05, 1.0), "the servo never closes beyond this"),
        Param("open_margin", float, 0.05, "1", (0.0, 1.0), "the servo never opens more than this below contact"),
        Param("slip_boost", float, 0.25, "1", (0.0, 5.0),
              "raise the target by this share on each drop-guard detection (up to the deformation limit)"),
        Param("lost_s", float, 0.4, "s", (0.05, 10.0),
              "fail when a finger is at the closure limit with under half the target this long"),
        Param("duration_s", float, 0.0, "s", (0.0, 600.0), "succeed after this long once settled (0: run on)"),
        Param("handoff_s", float, 0.2, "s", (0.0, 10.0),
              "continue from a force servo that ran this recently (bumpless: its last closure command, not the "
              "fingers' present closure, which lags it under load; 0: always start from the present closure)"),
        Param("fallback", str, "fail", doc="without a usable stiffness estimate: fail; hold the force present "
              "at the start (e.g. after a visual squeeze), or else carry; or the force that carries the "
              "estimated mass", choices=("fail", "present", "carry")),
        Param("grip_force", str, "each", doc="the force each finger's servo acts on: its own reading, or the "
              "larger of the fingers' readings (an item held between two fingers presses both equally, so a "
              "finger touching it off its sensing pad, reading low, would otherwise close on without end)",
              choices=("each", "max")),
        Param("hard", str, "servo", doc="for an item recognised as hard: servo its force, or leave the grip "
              "to the closure the hand was last told (a rigid item's force follows the closure; the servo's "
              "corrections to a noisy, off-pad reading only jolt it, and a lift's tightenings then stand)",
              choices=("servo", "closure")),
        Param("infeasible", str, "fail", doc="when no force both carries and spares the product: fail; hold at "
              "the deformation limit; or hold the present grip (e.g. what a visual squeeze reached after "
              "`hold_feasible` failed), raised towards carrying up to the probe's force; past the deformation "
              "limit only when a squeeze ended on its grasp index (it watched the deformation itself)",
              choices=("fail", "spare", "present")),
    )
    reads = (K.HAND_STATE, K.FORCE_N)
    optional_reads = (K.STIFFNESS, K.CONTACT_CLOSURE, K.HAND_SHIFT, K.GUARD_EVENTS, K.GRASP_DECISION)
    writes = (K.FORCE_TARGET, K.FORCE_SERVO)
    uses = ("hand", "force")

    def initialise(self) -> None:
        self.started_s = self.now()
        self.last_t = self.started_s
        self.problem = ""
        cell = self.require_cell()
        self.fingers = tuple(cell.hand.fingers)
        if self.p.current_ma > 0:
            cell.hand.set_current_limit_ma(self.p.current_ma)  # the force a servo can reach
        present = closures(self.read(K.HAND_STATE), self.fingers)
        # bumpless: continue from the grip the last stage commanded (the probe's or the squeeze's last
        # step), not the present closure, which a loaded finger lags: restarting there drops the grip
        commanded = getattr(cell.hand, "commanded", None) or {}
        self.base = {f: float(commanded.get(f, present[f])) for f in self.fingers}
        previous = self.read(K.FORCE_SERVO) or {}
        handed = previous.get("closure") or {}
        self.handed_target_n: float | None = None
        if (self.p.handoff_s > 0 and set(handed) >= set(self.fingers)
                and self.started_s - float(previous.get("time_s", -1e9)) <= self.p.handoff_s):
            self.handed_target_n = float(previous.get("target_n") or 0.0) or None
            # a loaded finger sits short of its command: restarting from the present closure would
            # drop the grip, so continue from the last command (less any in-hand shift offset)
            shift = self.read(K.HAND_SHIFT) or {}
            self.base = {f: float(handed[f]) - float(shift.get(f, 0.0)) for f in self.fingers}
        contact = self.read(K.CONTACT_CLOSURE) or {}
        self.floor = {f: max(0.0, float(contact.get(f, present[f])) - self.p.open_margin) for f in self.fingers}
        self.integral = dict.fromkeys(self.fingers, 0.0)
        self.on_target = 0
        self.settled_s: float | None = None
        self.starved_since: float | None = None
        self.guard_seen = len(self.read(K.GUARD_EVENTS) or [])
        self.command: dict[str, float] = dict(self.base)
        stiffness = self.read(K.STIFFNESS) or {}
        self.k = stiffness.get("stiffness_n_per_mm") if not stiffness.get("refused") else None
        self.passive = (self.p.hard == "closure" and not stiffness.get("refused")
                        and stiffness.get("class") == "hard")
        if self.passive:
            self.emit("force_passive", "hard item: its grip stays at the closure the hand was last told "
                                       "(hard: closure)", closure={f: round(v, 4) for f, v in self.base.items()})
        try:
            self.target_n, self.target_max_n = self._choose_target(stiffness)
        except (S.NoFeasibleForce, ValueError) as e:
            self.problem = str(e)
            self.target_n, self.target_max_n = 0.0, 0.0
        g_hand = self.p.hand_n_per_closure
        if g_hand <= 0:
            cal = hand_calibration_for(cell.config)
            g_hand = cal.servo_n_per_closure if cal is not None else DEFAULT_SERVO_N_PER_CLOSURE
        self.travel_mm, self.travel_from = travel_mm_per_closure_for(cell.config, self.p.travel_mm_per_closure)
        if self.k and self.travel_from == TRAVEL_FALLBACK:
            self.emit("travel_default", f"fingertip travel: {TRAVEL_FALLBACK}", travel_mm_per_closure=self.travel_mm)
        # a refused probe's slope classifies nothing, but it is the item the servo drives: normalising
        # the gains by the hand alone makes the servo several times too slow on a soft item
        k_plant = self.k or refused_slope_n_per_mm(stiffness)
        if k_plant:
            # both fingers close together: the compression grows by twice one finger's travel
            g_object = 2.0 * float(k_plant) * self.travel_mm
            self.plant_n_per_closure = 1.0 / (1.0 / g_object + 1.0 / g_hand)
        else:
            self.plant_n_per_closure = g_hand
        # the feed-forward step needs a plant model: a hard item's k is only a lower bound (stepping on
        # it overshot a toy cake's 6.5 N target to 9.2 N; on the hand's own gain, to 8.9 N, as its
        # force lags the closure), so it gets the PI alone
        bound = bool(self.k) and bool(stiffness.get("bound"))
        self.preload = self.p.feedforward > 0 and self.p.ki > 0 and not bound

    def _choose_target(self, stiffness: dict[str, Any]) -> tuple[float, float]:
        if self.p.target_n > 0:
            target = min(self.p.target_n, self.p.max_force_n)
            return target, target
        if not stiffness or stiffness.get("refused") or not stiffness.get("stiffness_n_per_mm"):
            return self._fallback_target(stiffness)
        plan = hold_plan(stiffness, self.p)
        try:
            hold = choose_or_explain(plan, stiffness, self.p)
        except S.NoFeasibleForce as e:
            if self.p.infeasible == "fail":
                raise
            if self.p.infeasible == "present":
                # the stiffness cannot choose: hold what the stage before established
                gentlest = plan.gentlest(self.p)
                deform_max = gentlest.deform_max_n
                # a visual squeeze that ended on its grasp index watched the deformation itself: its
                # grip stands (the limit above is F / k extrapolated from the probe's k: a tofu block
                # probed at 0.15 N/mm, half its usual, was squeezed to 2.8 N undamaged, then held at
                # the 1.26 N limit and dropped); without one, the limit caps the present grip
                squeezed = self.read(K.GRASP_DECISION) is not None
                cap = None if squeezed else max(self.p.min_force_n, deform_max)
                target = self._present_target(stiffness, f"{e}", cap_n=cap)
                if target is None:
                    target = gentlest.force_n
                    self.emit("force_infeasible", f"{e}; no grip to hold: holding at {target:.2f} N",
                              target_n=round(target, 3))
                return target, max(target, deform_max)
            # the product comes first: hold at the most the deformation allows, and say so
            hold = plan.gentlest(self.p)
            self.emit("force_infeasible", f"{e}; holding at {hold.force_n:.2f} N", target_n=round(hold.force_n, 3))
        carry = ("carrying needs more" if math.isnan(hold.carry_min_n)
                 else f"carry needs {hold.carry_min_n:.2f} N")
        self.emit("force_target", f"{hold.force_n:.2f} N per finger ({carry}, deformation allows "
                                  f"{hold.deform_max_n:.2f} N)",
                  target_n=round(hold.force_n, 3),
                  carry_min_n=None if math.isnan(hold.carry_min_n) else round(hold.carry_min_n, 3),
                  deform_max_n=round(hold.deform_max_n, 3),
                  predicted_deformation_mm=round(hold.predicted_deformation_mm, 3))
        return hold.force_n, hold.deform_max_n

    def _present_target(self, stiffness: dict[str, Any], why: str, cap_n: float | None = None) -> float | None:
        """The present grip as the target: a servo's that ran just before, or the measured force
        (raised towards carrying the estimated mass, never past the probe's force), at most `cap_n`;
        None when there is no grip to hold."""
        cap = self.p.max_force_n if cap_n is None else min(cap_n, self.p.max_force_n)
        capped = f", capped at {cap:.2f} N" if cap_n is not None else ""
        if self.handed_target_n is not None:
            # a servo ran just before (e.g. the pre-lift hold): its target is the present grip, the
            # measured force only fluctuates around it
            target = min(self.handed_target_n, cap)
            self.emit("force_target", f"{target:.2f} N per finger: the grip held just before ({why})",
                      target_n=round(target, 3))
            return target
        forces = self.read(K.FORCE_N) or {}
        present = min((float(forces.get(f, 0.0)) for f in self.fingers), default=0.0)
        if present < self.p.min_force_n:
            return None
        target = min(present, cap)
        note = ""
        probed = probe_peak_n(stiffness, self.p.grip_force)
        mass_g = self.p.mass_g or float(stiffness.get("mass_g") or 0.0)
        if mass_g > 0 and probed is not None:
            # a squeeze that stopped early (a rigid item's hand stalls at once) may leave less than
            # carrying needs: raise it towards the carry force, but never past what the probe
            # pressed the item with (the item is known to take that)
            carry = S.carry_force_n(mass_g / 1000.0, self.p.friction, self.p.accel_m_s2, self.p.safety,
                                    self.p.min_force_n)
            raised = min(carry, probed, cap)
            if raised > target:
                note = (f", raised to {raised:.2f} N (carrying ~{mass_g:.0f} g needs {carry:.2f} N; the "
                        f"probe pressed it with {probed:.2f} N)")
                target = raised
        self.emit("force_target", f"{target:.2f} N per finger: the present grip{note}{capped} ({why})",
                  target_n=round(target, 3), present_n=round(present, 3))
        return target

    def _fallback_target(self, stiffness: dict[str, Any]) -> tuple[float, float]:
        """Without a usable stiffness estimate: the `fallback` choice."""
        reason = stiffness.get("refused") if stiffness else "no stiffness estimate on the blackboard"
        why = f"no stiffness: {reason}"
        if self.p.fallback == "present":
            target = self._present_target(stiffness, why)
            if target is not None:
                return target, target
        mass_g = self.p.mass_g or float(stiffness.get("mass_g") or 0.0)
        if self.p.fallback in ("present", "carry") and mass_g > 0:
            # no stiffness: the least force that carries the estimated mass, within the hand limit...
            carry = S.carry_force_n(mass_g / 1000.0, self.p.friction, self.p.accel_m_s2, self.p.safety,
                                    self.p.min_force_n)
            target = min(carry, self.p.max_force_n)
            # ...but never more than a refused probe pressed the item: nothing says it takes more
            # (the size-based mass of a light, porous item is far too high: a 30 g cream puff was
            # estimated at ~98 g and crushed at the 3.6 N that carries it)
            probed = probe_peak_n(stiffness, self.p.grip_force)
            note = ""
            if probed is not None and probed < target:
                target = max(probed, min(self.p.min_force_n, target))
                note = f", capped at the {probed:.2f} N the probe pressed it with"
            self.emit("force_target", f"{target:.2f} N per finger: carries ~{mass_g:.0f} g{note} ({why})",
                      target_n=round(target, 3), carry_min_n=round(carry, 3),
                      probe_peak_n=None if probed is None else round(probed, 3))
            return target, target
        raise ValueError(f"no force target: give target_n or estimate the stiffness first ({reason})")

    def update(self) -> Status:
        if self.problem:
            return self.fail(self.problem)
        if self.passive:
            self.feedback_message = "hard item: grip left to the closure"
            return Status.RUNNING
        now = self.now()
        dt = max(0.0, now - self.last_t)
        self.last_t = now
        self._react_to_guards()
        forces = self.read(K.FORCE_N) or {}
        shift = self.read(K.HAND_SHIFT) or {}
        hand = self.require_cell().hand
        target = self.target_n
        errors: dict[str, float] = {}
        g = self.plant_n_per_closure
        grip_n = max((float(forces.get(f, 0.0)) for f in self.fingers), default=0.0)
        for f in self.fingers:
            measured = grip_n if self.p.grip_force == "max" else float(forces.get(f, 0.0))
            e = target - measured
            errors[f] = e
            offset = float(shift.get(f, 0.0))
            # an in-hand move retreats one finger on purpose: the floor moves with it
            lo, hi = max(0.0, self.floor[f] + min(0.0, offset)), self.p.max_closure
            base = self.base[f] + offset
            if self.preload:
                # a step of feedforward x e over the plant gain, held by the integral
                self.integral[f] = self.p.feedforward * e / self.p.ki
            trial = self.integral[f] + e * dt
            u = base + (self.p.kp * e + self.p.ki * trial) / g
            # anti-windup: integrate only while the command is inside the hand limits
            if lo <= u <= hi:
                self.integral[f] = trial
            self.command[f] = min(hi, max(lo, u))
        self.preload = False
        hand.command(self.command)
        self.write(K.FORCE_TARGET, dict.fromkeys(self.fingers, target))
        within = all(abs(errors[f]) <= self.p.tolerance * target for f in self.fingers)
        self.on_target = self.on_target + 1 if within else 0
        if self.settled_s is None and self.on_target >= self.p.settle_ticks:
            self.settled_s = now
            self.emit("force_settled", f"within {100 * self.p.tolerance:.0f} % of {target:.2f} N after "
                                       f"{now - self.started_s:.2f} s", target_n=round(target, 3),
                      settle_time_s=round(now - self.started_s, 3),
                      **{f"force_{f}_n": round(float(forces.get(f, 0.0)), 3) for f in self.fingers})
        self.write(K.FORCE_SERVO, {"time_s": now, "settled": self.settled_s is not None, "on_target": within,
                                   "target_n": target, "error_n": errors, "closure": dict(self.command),
                                   "plant_n_per_closure": g})
        starving = [f for f in self.fingers if self.command[f] >= self.p.max_closure - 1e-6
                    and (grip_n if self.p.grip_force == "max" else float(forces.get(f, 0.0))) < 0.5 * target]
        if starving:
            self.starved_since = now if self.starved_since is None else self.starved_since
            if now - self.starved_since >= self.p.lost_s:
                return self.fail(f"{', '.join(starving)} finger at the closure limit {self.p.max_closure:g} "
                                 f"with under half the target {target:.2f} N: object lost or too soft",
                                 target_n=target)
        else:
            self.starved_since = None
        if self.p.duration_s > 0 and self.settled_s is not None and now - self.started_s >= self.p.duration_s:
            self.feedback_message = f"held {target:.2f} N for {self.p.duration_s:g} s"
            return Status.SUCCESS
        self.feedback_message = "holding " + ", ".join(
            f"{f} {float(forces.get(f, 0.0)):.2f}/{target:.2f} N" for f in self.fingers)
        return Status.RUNNING

    def _react_to_guards(self) -> None:
        events = self.read(K.GUARD_EVENTS) or []
        if len(events) < self.guard_seen:  # a new lift started its own list
            self.guard_seen = 0
        new = events[self.guard_seen:]
        self.guard_seen = len(events)
        for ev in new:
            if self.p.slip_boost <= 0 or self.target_n >= self.target_max_n:
                break
            kind = ev.get("kind", "") if isinstance(ev, dict) else str(ev)
            old = self.target_n
            self.target_n = min(self.target_max_n, self.target_n * (1.0 + self.p.slip_boost))
            self.on_target = 0
            self.emit("force_boost", f"{kind or 'guard'} detection: target {old:.2f} -> {self.target_n:.2f} N",
                      target_n=round(self.target_n, 3))

    def terminate(self, new_status: Status) -> None:
        # Leave the fingers where the servo had them: the hand holds its last command.
        if new_status == Status.INVALID and getattr(self, "command", None):
            self.emit("force_hold_end", "servo stopped; the hand keeps its last closure",
                      target_n=round(getattr(self, "target_n", 0.0), 3))
