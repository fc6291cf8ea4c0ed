"""`force_hold`: a force servo on the grip, per finger, meant to run beside the lift (a parallel).

The target comes from the stiffness estimate (`vfgrasp_bt.core.hold`): F* per finger such that
2 mu F* carries the object under the lift acceleration while the predicted deformation F*/k stays
under the allowance, or from `target_n`, the present grip or the carry force when there is no
usable estimate. Each tick a PI law on the force error moves each finger's closure
(`vfgrasp_bt.core.force_servo`: gains normalised by the plant gain, a feed-forward pre-load on the
first tick, anti-windup). Closures stay within the contact closure and `max_closure` (and the
runner's limit guard clamps every command). `/hand/shift_closure` offsets are added for in-hand
moves.
"""

from __future__ import annotations

from py_trees.common import Status

from behaviours._common import closures
from behaviours.base import Param, VfBehaviour
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.calibration import TRAVEL_FALLBACK, hand_calibration_for, travel_mm_per_closure_for
from vfgrasp_bt.core.force_servo import (
    DEFAULT_SERVO_N_PER_CLOSURE,
    ForceServo,
    ServoSettings,
    acted_force,
    handed_over,
    plant_gain_n_per_closure,
)
from vfgrasp_bt.core.hold import (
    HOLD_CHOICE_PARAMS,
    HoldRules,
    PresentGrip,
    TargetPolicy,
    hold_target,
    refused_slope_n_per_mm,
)
from vfgrasp_bt.core.stiffness import NoFeasibleForce
from vfgrasp_bt.core.types import PerFinger


class ForceHold(VfBehaviour):
    """Reach and keep a grip force per finger with a PI servo acting on finger closure; the target
    is chosen from the estimated stiffness (or given). Keeps running (for a parallel branch beside
    the lift) unless `duration_s` is set, and stops commanding the hand once a place beside it
    starts setting the item down (`/place/setting_down`); fails when the force cannot be reached
    within the hand limits (object lost) or no target can be chosen."""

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
        Param("servo_n_per_closure", float, 0.0, "N", (0.0, 10000.0),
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
              "on each slip seen, raise the target by this share of it (at least `slip_step_n`), up to the "
              "ceiling (the deformation limit, max_force_n): a drop or rotation guard detection (not an item "
              "pushed up into the hand), or a grip force lost (`loss_share`)"),
        Param("slip_step_n", float, 0.0, "N", (0.0, 50.0), "the least rise per slip seen"),
        Param("loss_share", float, 0.0, "1", (0.0, 1.0),
              "once settled, a grip force under this share of the target for `loss_s` is a slip (0: not watched)"),
        Param("loss_s", float, 0.2, "s", (0.0, 10.0), "how long the grip force must stay low to count as a slip"),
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
        Param("infeasible", str, "fail", doc="when no force both carries and spares the product: fail; hold at "
              "the deformation limit; or hold the present grip (e.g. what a visual squeeze reached after "
              "`hold_feasible` failed), raised towards carrying up to the probe's force; past the deformation "
              "limit only when a squeeze ended on its grasp index (it watched the deformation itself)",
              choices=("fail", "spare", "present")),
    )
    reads = (K.HAND_STATE, K.FORCE_N)
    optional_reads = (K.STIFFNESS, K.CONTACT_CLOSURE, K.HAND_SHIFT, K.GUARD_EVENTS, K.GRASP_DECISION,
                      K.GRASP_PRESHAPE, K.SETTING_DOWN)
    writes = (K.FORCE_TARGET, K.FORCE_SERVO, K.HOLD_AT_CEILING)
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
        base = {f: float(commanded.get(f, present[f])) for f in self.fingers}
        previous = self.read(K.FORCE_SERVO)
        handed = handed_over(previous, self.started_s, self.p.handoff_s, self.fingers)
        if handed:
            # continue from the last servo's command, less any in-hand shift offset
            shift = self.read(K.HAND_SHIFT) or {}
            base = {f: previous.closure[f] - float(shift.get(f, 0.0)) for f in self.fingers}
        contact = self.read(K.CONTACT_CLOSURE) or {}
        floor = {f: max(0.0, float(contact.get(f, present[f])) - self.p.open_margin) for f in self.fingers}
        self.guard_seen = len(self.read(K.GUARD_EVENTS) or [])
        self.low_since: float | None = None
        estimate = self.read(K.STIFFNESS)
        accepted = estimate is not None and estimate.accepted
        k = estimate.stiffness_n_per_mm if accepted else None
        forces = self.read(K.FORCE_N) or {}
        preshape = self.read(K.GRASP_PRESHAPE)
        grip = PresentGrip((previous.target_n or None) if handed else None,
                           min((float(forces.get(f, 0.0)) for f in self.fingers), default=0.0),
                           self.read(K.GRASP_DECISION) is not None, preshape is None or preshape.low)
        values = self.p.as_dict()
        try:
            chosen = hold_target(estimate, HoldRules.from_params(values), TargetPolicy.from_params(values), grip)
            self.target_n, self.target_max_n = chosen.target_n, chosen.max_n
            for notice in chosen.notices:
                self.emit(notice.kind, notice.message, **notice.values)
        except (NoFeasibleForce, ValueError) as e:
            self.problem = str(e)
            self.target_n, self.target_max_n = 0.0, 0.0
        g_hand = self.p.servo_n_per_closure
        if g_hand <= 0:
            cal = hand_calibration_for(cell.config)
            g_hand = cal.servo_n_per_closure if cal is not None else DEFAULT_SERVO_N_PER_CLOSURE
        travel_mm, travel_from = travel_mm_per_closure_for(cell.config, self.p.travel_mm_per_closure)
        if k and travel_from == TRAVEL_FALLBACK:
            self.emit("travel_default", f"fingertip travel: {TRAVEL_FALLBACK}", travel_mm_per_closure=travel_mm)
        # a refused probe's slope classifies nothing, but it is the item the servo drives: normalising
        # the gains by the hand alone makes the servo several times too slow on a soft item
        plant = plant_gain_n_per_closure(k or refused_slope_n_per_mm(estimate), travel_mm, g_hand)
        # a hard item's k is only a lower bound: no plant model to size a feed-forward step on
        bound = bool(k) and estimate.bound
        self.servo = ForceServo(ServoSettings.from_params(values), base, floor, plant, plant_known=not bound)

    def update(self) -> Status:
        if self.problem:
            return self.fail(self.problem)
        if self.read(K.SETTING_DOWN):  # the place opens the fingers onto the table: the hand is its now
            self.feedback_message = "the place sets the item down: holding no longer"
            return Status.RUNNING
        now = self.now()
        dt = max(0.0, now - self.last_t)
        self.last_t = now
        self._react_to_guards()
        forces = self.read(K.FORCE_N) or {}
        acted = acted_force(forces, self.fingers, self.p.grip_force)
        self._watch_force_loss(now, acted)
        target = self.target_n
        step = self.servo.step(now, dt, target, acted, self.read(K.HAND_SHIFT) or {})
        hand = self.require_cell().hand
        hand.command(step.command)
        sent = getattr(hand, "commanded", None)
        if sent:
            self.servo.sent(sent)
        self.write(K.FORCE_TARGET, PerFinger(dict.fromkeys(self.fingers, target)))
        self.write(K.HOLD_AT_CEILING, self._at_ceiling())
        if step.settled_now:
            self.emit("force_settled", f"within {100 * self.p.tolerance:.0f} % of {target:.2f} N after "
                                       f"{now - self.started_s:.2f} s", target_n=round(target, 3),
                      settle_time_s=round(now - self.started_s, 3),
                      **{f"force_{f}_n": round(float(forces.get(f, 0.0)), 3) for f in self.fingers})
        self.write(K.FORCE_SERVO, self.servo.state(now, target, step))
        if step.lost:
            return self.fail(f"{', '.join(step.starving)} finger at the closure limit {self.p.max_closure:g} "
                             f"with under half the target {target:.2f} N: object lost or too soft", target_n=target)
        if self.p.duration_s > 0 and self.servo.settled_s is not None and now - self.started_s >= self.p.duration_s:
            self.feedback_message = f"held {target:.2f} N for {self.p.duration_s:g} s"
            return Status.SUCCESS
        self.feedback_message = "holding " + ", ".join(
            f"{f} {float(forces.get(f, 0.0)):.2f}/{target:.2f} N" for f in self.fingers)
        return Status.RUNNING

    def _react_to_guards(self) -> None:
        """Raise the target on each new guard detection of the item slipping or turning in the hand (a
        drop reading towards the palm is the item pushed up into the hand, not slipping out)."""
        events = self.read(K.GUARD_EVENTS) or []
        if len(events) < self.guard_seen:  # a new lift started its own list
            self.guard_seen = 0
        new = events[self.guard_seen:]
        self.guard_seen = len(events)
        for ev in new:
            if ev.kind == "drop" and ev.value < 0:
                continue
            self._rise(f"{ev.kind} detection")

    def _watch_force_loss(self, now: float, acted: dict[str, float]) -> None:
        """A settled grip whose force stays under `loss_share` of the target for `loss_s` is slipping."""
        if self.p.loss_share <= 0 or self.servo.settled_s is None:
            return
        if min(acted.values(), default=0.0) >= self.p.loss_share * self.target_n:
            self.low_since = None
            return
        self.low_since = now if self.low_since is None else self.low_since
        if now - self.low_since >= self.p.loss_s:
            self.low_since = None
            self._rise(f"grip force under {self.p.loss_share:g} of the target")

    def _at_ceiling(self) -> bool:
        """A slip can no longer raise the target: it is at its ceiling, or the hold does not rise."""
        return (self.p.slip_boost <= 0 and self.p.slip_step_n <= 0) or self.target_n >= self.target_max_n - 1e-9

    def _rise(self, why: str) -> None:
        """One step up the target (`slip_boost`, at least `slip_step_n`), never past the ceiling."""
        if self._at_ceiling():
            return
        old = self.target_n
        step = max(self.p.slip_boost * old, self.p.slip_step_n)
        self.target_n = min(self.target_max_n, old + step)
        self.servo.restart_settling()
        self.emit("force_boost", f"{why}: target {old:.2f} -> {self.target_n:.2f} N (at most "
                                 f"{self.target_max_n:.2f} N)", target_n=round(self.target_n, 3),
                  max_n=round(self.target_max_n, 3))

    def terminate(self, new_status: Status) -> None:
        # Leave the fingers where the servo had them: the hand holds its last command.
        if new_status == Status.INVALID and getattr(self, "servo", None) is not None:
            self.emit("force_hold_end", "servo stopped; the hand keeps its last closure",
                      target_n=round(getattr(self, "target_n", 0.0), 3))
