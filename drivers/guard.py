"""Limits enforced below the tree: whatever a behaviour asks, no command exceeds the recipe's
`limits:` (closure range and rate, current, grip force, arm speed, workspace). Every clamp is
counted so the run summary can say that a limit was hit.

The grip force limit acts on the cell's force estimate (the force source the cell reads: pad
sensors, the current model or a tactile sensor), read at most once per cell time: a finger whose
force has reached `max_grip_force_n` may not close further, one above it is opened by
`GRIP_RELIEF_STEP` every cycle (also when no behaviour commands it) until it is back under, and
one approaching it closes in small steps only. A value that is not a finite number (NaN, inf) or a
non-positive speed is a bug upstream, not something to clamp: it raises ValueError, which stops
the run through the safe-state path.

The limits hold from connect to close, not only from the first command: `GuardedHand.connect`
puts the limits the hand can hold as state on it before it connects (`apply_limits`), and the
safe state goes through the guards too (a safe-state current above the limit is lowered to it, an
`open` stops at `min_closure`).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

from drivers.protocols import Arm, Clock, ForceSensor, Hand, Motion
from vfgrasp_bt.core.limits import Limits
from vfgrasp_bt.core.types import ArmState, HandState, Pose

GRIP_RELIEF_STEP = 0.01
"""Closure a finger above the grip force limit is opened by per cycle: on the stiffest grip (the
hand's own compliance, ~25 N per unit closure) about 0.25 N, so the force comes back under the limit
within a few frames without letting go of the item."""
GRIP_SLOW_FROM = 0.6
GRIP_SLOW_STEP = 0.004
"""From this share of the grip force limit a finger closes at most GRIP_SLOW_STEP per cycle (~0.1 N
on the stiffest grip): a large step asked under the limit (a tightening, a servo's jump) would
otherwise carry the force well past it before the next reading."""


@runtime_checkable
class CurrentCap(Protocol):
    """A hand that can hold a current ceiling of its own (the simulated hand; the Dynamixel hand's
    Current Limit register)."""

    def cap_current_ma(self, current_ma: float) -> None: ...


class GuardedHand:
    """A Hand whose commands are clamped to `limits`."""

    def __init__(self, hand: Hand, limits: Limits, clock: Clock, force: ForceSensor | None = None):
        self.inner = hand
        self.limits = limits
        self.clock = clock
        self.force = force
        self.fingers = tuple(hand.fingers)
        self.clamps: Counter[str] = Counter()
        self._grip_n: dict[str, float] = {}
        self._grip_t: float | None = None
        self._last: dict[str, float] | None = None
        self._last_t: float = 0.0
        # The rate limit is measured from the last command of an earlier cycle, so several
        # commands within one cycle cannot add up to a faster move.
        self._base: dict[str, float] = {}
        self._base_t: float = 0.0

    def connect(self) -> None:
        """Connect with the limits already in place, so the hand holds none above them from its
        first frame."""
        self.apply_limits()
        self.inner.connect()
        self._last = None

    def apply_limits(self) -> None:
        """Put on the hand, as its state, the limits it holds between commands rather than per
        command: its current. A hand with a ceiling of its own (`CurrentCap`) starts at the lower of
        its own current and the limit; any other hand is set to the limit. Closure and closure
        rate are per-command limits, clamped in `command` (from the measured closure after connect)
        and `open`. A further limit the hand holds as state adds its step here."""
        if isinstance(self.inner, CurrentCap):
            self.inner.cap_current_ma(self.limits.max_current_ma)
        else:
            self.inner.set_current_limit_ma(self.limits.max_current_ma)

    def command(self, closure: Mapping[str, float]) -> None:
        lim = self.limits
        now = self.clock.now()
        if self._last is None:
            st = self.inner.state()
            self._last = {f: st.closure(f) for f in self.fingers}
            self._last_t = now
            self._base, self._base_t = dict(self._last), now
        elif now > self._last_t:
            self._base, self._base_t = dict(self._last), self._last_t
        dt = max(now - self._base_t, 1e-3)
        max_step = lim.max_closure_speed_per_s * dt
        out = {}
        for f, c in closure.items():
            v = float(c)
            if not math.isfinite(v):
                raise ValueError(f"hand command refused: closure {v} for finger '{f}' is not a finite number")
            v = self._grip_bound(f, v, now)
            if v > lim.max_closure:
                self.clamps["max_closure"] += 1
                v = lim.max_closure
            if v < lim.min_closure:
                self.clamps["min_closure"] += 1
                v = lim.min_closure
            # The reference is taken into the range, so a rate-limited step cannot leave it (a hand
            # held above max_closure opens to it at once rather than squeezing on at the rate limit).
            prev = min(lim.max_closure, max(lim.min_closure, self._base.get(f, v)))
            if abs(v - prev) > max_step + 1e-12:
                self.clamps["max_closure_speed_per_s"] += 1
                v = prev + max_step if v > prev else prev - max_step
            out[f] = v
        self._last = {**self._last, **out}
        self._last_t = now
        self.inner.command(out)

    def set_current_limit_ma(self, current_ma: float) -> None:
        current_ma = float(current_ma)
        if not math.isfinite(current_ma) or current_ma < 0:
            raise ValueError(f"hand current limit refused: {current_ma} mA is not a finite number >= 0")
        if current_ma > self.limits.max_current_ma:
            self.clamps["max_current_ma"] += 1
            current_ma = self.limits.max_current_ma
        self.inner.set_current_limit_ma(current_ma)

    def state(self) -> HandState:
        return self.inner.state()

    @property
    def commanded(self) -> dict[str, float] | None:
        """The closure last sent per finger (after clamping), or None since a hold / open / relax.

        A loaded finger sits short of its command (the servo pushes on the item): a behaviour that
        takes over a grip continues from this, not from the present closure, or the grip drops."""
        return None if self._last is None else dict(self._last)

    def flush(self) -> None:
        self._grip_relief()
        self.inner.flush()

    def _grip_forces(self, now: float) -> dict[str, float]:
        """The force estimate per finger (N), read once per cell time; empty without a force source."""
        if self.force is None:
            return {}
        if self._grip_t != now:
            self._grip_n = {f: float(v) for f, v in self.force.read().items()}
            self._grip_t = now
        return self._grip_n

    def _grip_bound(self, finger: str, closure: float, now: float) -> float:
        """`closure` for `finger` under the grip force limit, against the closure sent in an earlier
        cycle: at most GRIP_SLOW_STEP closer near the limit, no closer at it, a step more open above it."""
        limit = self.limits.max_grip_force_n
        force = self._grip_forces(now).get(finger, 0.0)
        if force < GRIP_SLOW_FROM * limit:
            return closure
        ref = self._base.get(finger, closure)
        cap = ref - GRIP_RELIEF_STEP if force > limit else ref if force >= limit else ref + GRIP_SLOW_STEP
        if closure > cap + 1e-12:
            self.clamps["max_grip_force_n"] += 1
            return cap
        return closure

    def _grip_relief(self) -> None:
        """Open a finger above the grip force limit even when no behaviour commanded it this cycle
        (a hold that leaves the grip to the last closure): commanding the last closure again goes
        through `_grip_bound`. Not after hold / open / relax: the hand is not being commanded."""
        if self._last is None or self.force is None:
            return
        forces = self._grip_forces(self.clock.now())
        over = {f: self._last[f] for f in self.fingers
                if f in self._last and forces.get(f, 0.0) > self.limits.max_grip_force_n}
        if over:
            self.command(over)

    def hold(self) -> None:
        self._last = None
        self.inner.hold()

    def open(self) -> None:
        """Open as far as the limits allow: to `min_closure` when it is above 0. One final command
        (the safe state's), not rate-limited: the rate limit shapes commands over cycles."""
        self._last = None
        if self.limits.min_closure > 0:
            self.clamps["min_closure"] += 1
            self.inner.command({f: self.limits.min_closure for f in self.fingers})
        else:
            self.inner.open()

    def relax(self) -> None:
        self._last = None
        self.inner.relax()

    def close(self) -> None:
        self.inner.close()

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)


class GuardedArm:
    """An Arm whose moves are clamped to the workspace box and the speed limit."""

    def __init__(self, arm: Arm, limits: Limits):
        self.inner = arm
        self.limits = limits
        self.clamps: Counter[str] = Counter()

    def connect(self) -> None:
        self.inner.connect()

    def move_to(self, pose: Pose, speed_mm_s: float, accel_mm_s2: float | None = None) -> Motion:
        lim = self.limits
        speed_mm_s = float(speed_mm_s)
        if not math.isfinite(speed_mm_s) or speed_mm_s <= 0:
            raise ValueError(f"arm move refused: speed {speed_mm_s} mm/s is not a finite number > 0")
        if not all(math.isfinite(v) for v in pose.as_tuple()):
            raise ValueError(f"arm move refused: target {pose} is not finite")
        if speed_mm_s > lim.max_arm_speed_mm_s:
            self.clamps["max_arm_speed_mm_s"] += 1
            speed_mm_s = lim.max_arm_speed_mm_s
        if accel_mm_s2 is not None:
            accel_mm_s2 = float(accel_mm_s2)
            if not math.isfinite(accel_mm_s2) or accel_mm_s2 <= 0:
                raise ValueError(f"arm move refused: acceleration {accel_mm_s2} mm/s^2 is not a finite number > 0")
            if accel_mm_s2 > lim.max_arm_accel_mm_s2:
                self.clamps["max_arm_accel_mm_s2"] += 1
                accel_mm_s2 = lim.max_arm_accel_mm_s2
        xyz = []
        for v, lo, hi in zip((pose.x_mm, pose.y_mm, pose.z_mm), lim.workspace_min_mm, lim.workspace_max_mm,
                             strict=True):
            if v < lo or v > hi:
                self.clamps["workspace"] += 1
            xyz.append(min(hi, max(lo, v)))
        return self.inner.move_to(Pose(*xyz, pose.r_deg), speed_mm_s, accel_mm_s2)

    def pose(self) -> Pose:
        return self.inner.pose()

    def stop(self) -> None:
        self.inner.stop()

    def state(self) -> ArmState:
        return self.inner.state()

    def close(self) -> None:
        self.inner.close()

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)
