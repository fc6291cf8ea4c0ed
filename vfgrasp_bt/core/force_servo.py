"""The grip force servo's law (`force_hold`): per finger, a PI on the force error moves the closure. Pure.

The gains are normalised by the plant gain dF/dclosure: the object's stiffness (both fingers close
together, so the compression grows by twice one finger's travel) in series with the hand's own
(the servo's gain on a rigid item, `HandCalibration.servo_n_per_closure`), so one set of gains fits
soft and hard products. On the first step the integral can be pre-loaded with a share of the error
(`feedforward`): the closure step the plant model says reaches most of the target at once, which
the PI would otherwise build up over several ticks. That needs a plant model: not when the item's
k is only a hard item's lower bound (a step sized on it, or on the hand's own gain, overshoots, as
the force lags the closure), which gets the PI alone. Commands stay between a floor below the
contact closure and `max_closure`; the integral integrates only while the command is inside them
(anti-windup).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from vfgrasp_bt.core.params import FromParams
from vfgrasp_bt.core.types import PerFinger

DEFAULT_SERVO_N_PER_CLOSURE = 25.0
"""Plant gain used only when the cell has no hand calibration (say so: run `vfgrasp calibrate hand`)."""


def plant_gain_n_per_closure(k_n_per_mm: float | None, travel_mm_per_closure: float,
                             servo_n_per_closure: float) -> float:
    """dF/dclosure of one finger: the item (k N/mm; None or 0: unknown) in series with the hand."""
    if not k_n_per_mm:
        return servo_n_per_closure
    # both fingers close together: the compression grows by twice one finger's travel
    g_object = 2.0 * float(k_n_per_mm) * travel_mm_per_closure
    return 1.0 / (1.0 / g_object + 1.0 / servo_n_per_closure)


def acted_force(forces: Mapping[str, float], fingers: Sequence[str], grip_force: str) -> dict[str, float]:
    """The force each finger's servo acts on: its own reading (`each`), or the larger of the
    fingers' readings (`max`: an item between two fingers presses both alike, and a finger touching
    it off its sensing pad reads low)."""
    grip_n = max((float(forces.get(f, 0.0)) for f in fingers), default=0.0)
    return {f: grip_n if grip_force == "max" else float(forces.get(f, 0.0)) for f in fingers}


@dataclass(frozen=True)
class ServoState:
    """The force servo's state after a tick (`/force/servo`): when, whether it has settled and is on
    target now, the target and error per finger (N), the closure it commanded, its plant gain."""

    time_s: float
    settled: bool
    on_target: bool
    target_n: float
    error_n: PerFinger
    closure: PerFinger
    plant_n_per_closure: float


def handed_over(previous: ServoState | None, now_s: float, handoff_s: float, fingers: Sequence[str]) -> bool:
    """A servo ran within `handoff_s` (0: never continue) on these fingers: continue from its last
    command, not the present closure, which a loaded finger lags (restarting there drops the grip)."""
    return (previous is not None and handoff_s > 0 and set(previous.closure) >= set(fingers)
            and now_s - previous.time_s <= handoff_s)


@dataclass(frozen=True)
class ServoSettings(FromParams):
    """`force_hold`'s law and bookkeeping parameters."""

    kp: float
    ki: float
    feedforward: float
    tolerance: float
    settle_ticks: int
    max_closure: float
    lost_s: float



@dataclass(frozen=True)
class ServoStep:
    """One step's outcome: the closure to command, the force errors (N), whether every finger is
    within the tolerance, whether it settled on this step, and the fingers at the closure limit
    with under half the target (`lost`: for `lost_s` in a row)."""

    command: PerFinger
    error_n: PerFinger
    on_target: bool
    settled_now: bool
    starving: tuple[str, ...]
    lost: bool


class ForceServo:
    """The PI law with its integral, its last command and its settle / starve bookkeeping."""

    def __init__(self, settings: ServoSettings, base: Mapping[str, float], floor: Mapping[str, float],
                 plant_n_per_closure: float, plant_known: bool = True):
        """`base`: the closure the command is relative to; `floor`: the least closure per finger;
        `plant_known` False: no feed-forward step (the plant gain is a guess)."""
        self.s = settings
        self.fingers = tuple(base)
        self.base = dict(base)
        self.floor = dict(floor)
        self.plant_n_per_closure = plant_n_per_closure
        self.preload = settings.feedforward > 0 and settings.ki > 0 and plant_known
        self.integral = dict.fromkeys(self.fingers, 0.0)
        self.command = dict(self.base)
        self.on_target = 0
        self.settled_s: float | None = None
        self.starved_since: float | None = None
        self._error = dict.fromkeys(self.fingers, 0.0)
        self._offset = dict.fromkeys(self.fingers, 0.0)

    def step(self, now_s: float, dt_s: float, target_n: float, measured: Mapping[str, float],
             shift: Mapping[str, float]) -> ServoStep:
        """Move each finger's command on its force error; `shift` offsets (in-hand moves) are added
        to the base and move the floor of a finger they retreat."""
        s, g = self.s, self.plant_n_per_closure
        errors: dict[str, float] = {}
        for f in self.fingers:
            e = target_n - measured[f]
            errors[f] = e
            offset = float(shift.get(f, 0.0))
            self._error[f], self._offset[f] = e, offset
            # an in-hand move retreats one finger on purpose: the floor moves with it
            lo, hi = max(0.0, self.floor[f] + min(0.0, offset)), s.max_closure
            base = self.base[f] + offset
            if self.preload:
                # a step of feedforward x e over the plant gain, held by the integral
                self.integral[f] = s.feedforward * e / s.ki
            trial = self.integral[f] + e * dt_s
            u = base + (s.kp * e + s.ki * trial) / g
            # anti-windup: integrate only while the command is inside the hand limits
            if lo <= u <= hi:
                self.integral[f] = trial
            self.command[f] = min(hi, max(lo, u))
        self.preload = False
        within = all(abs(errors[f]) <= s.tolerance * target_n for f in self.fingers)
        self.on_target = self.on_target + 1 if within else 0
        settled_now = self.settled_s is None and self.on_target >= s.settle_ticks
        if settled_now:
            self.settled_s = now_s
        starving = tuple(f for f in self.fingers if self.command[f] >= s.max_closure - 1e-6
                         and measured[f] < 0.5 * target_n)
        lost = False
        if starving:
            self.starved_since = now_s if self.starved_since is None else self.starved_since
            lost = now_s - self.starved_since >= s.lost_s
        else:
            self.starved_since = None
        return ServoStep(PerFinger(self.command), PerFinger(errors), within, settled_now, starving, lost)

    def sent(self, closure: Mapping[str, float]) -> None:
        """What the hand was actually sent for the last step (a limit below the tree may have held a
        finger back): the integral is recomputed so that this step's law gives that closure, so it
        does not wind up against the limit and jump past it once the limit lets go (back-calculation)."""
        s, g = self.s, self.plant_n_per_closure
        for f in self.fingers:
            actual = float(closure.get(f, self.command[f]))
            if actual < self.command[f] - 1e-9 and s.ki > 0:
                base = self.base[f] + self._offset[f]
                self.integral[f] = ((actual - base) * g - s.kp * self._error[f]) / s.ki
                self.command[f] = actual

    def restart_settling(self) -> None:
        """The target moved: count the ticks on target afresh."""
        self.on_target = 0

    def state(self, now_s: float, target_n: float, step: ServoStep) -> ServoState:
        return ServoState(now_s, self.settled_s is not None, step.on_target, target_n, step.error_n,
                          step.command, self.plant_n_per_closure)
