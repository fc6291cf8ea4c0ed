"""A finger's contact with the item while the hand closes: its contour overlaps the object's by more
than a threshold (the method's visual contact), confirmed, since an eye-in-hand view overlaps
finger and object before they touch.

A touch is confirmed by
- force: the finger's measured force stays at `contact_force_n` for `force_frames` frames (soft,
  light or round items give way or roll instead of stalling the finger);
- partner force: a finger already stopped at contact feels the item pressed into it (its force
  rose by `contact_force_n` since its own touch): the other finger is pressing the item off its
  own sensing pad, the item held between the two;
- partner pushed back: without a force source the same push shows in the joints, the finger
  stopped at contact is pushed open by more than `pushback_closure`;
- stall: the finger stopped closing over `stall_frames` frames after having closed at all.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from vfgrasp_bt.core.perception.contact import Contact
from vfgrasp_bt.core.types import PerFinger


@dataclass(frozen=True)
class TouchSettings:
    """Thresholds of the confirmation (the `close_until_contact` parameters of the same names)."""

    overlap_px: float        # finger / object overlap counted as visual contact
    stall_frames: int        # frames the finger must have stopped over (0: the overlap alone)
    stall_closure: float     # closure change over stall_frames counted as stopped
    contact_force_n: float   # force confirming a touch (0: no force confirmation)
    pushback_closure: float  # opening of a stopped finger that confirms the other's touch (0: off)
    force_frames: int        # frames in a row the force must hold


@dataclass(frozen=True)
class Touch:
    """A confirmed touch: the finger, its closure and overlap then, what confirmed it, and its
    measured force (None without a force source)."""

    finger: str
    closure: float
    overlap_px: int
    confirmed_by: str  # "force", "partner force", "partner pushed back" or "stall"
    force_n: float | None


class TouchWatch:
    """Confirms each finger's touch, frame by frame, from the closures the hand started closing at."""

    def __init__(self, settings: TouchSettings, start_closure: Mapping[str, float]):
        self.s = settings
        self.start_closure = PerFinger(start_closure)
        self.fingers = tuple(start_closure)
        self.touched: dict[str, float] = {}
        self.history: dict[str, list[float]] = {f: [] for f in self.fingers}
        self.pressed_frames: dict[str, int] = dict.fromkeys(self.fingers, 0)
        self.partner_frames: dict[str, int] = dict.fromkeys(self.fingers, 0)
        self.touch_force_n: dict[str, float] = {}

    @property
    def all_touched(self) -> bool:
        return len(self.touched) == len(self.fingers)

    def new_frame(self, present: Mapping[str, float], forces: Mapping[str, float] | None) -> None:
        """Take a new camera frame's closures and forces into the stall and force counts."""
        s = self.s
        for f in self.fingers:
            self.history[f] = [*self.history[f], present[f]][-(s.stall_frames + 1):]
            pressing = forces is not None and float(forces.get(f, 0.0)) >= s.contact_force_n
            self.pressed_frames[f] = self.pressed_frames[f] + 1 if pressing else 0
            pushed = forces is not None and any(
                float(forces.get(t, 0.0)) - f0 >= s.contact_force_n
                for t, f0 in self.touch_force_n.items() if t != f)
            self.partner_frames[f] = self.partner_frames[f] + 1 if pushed else 0

    def confirm(self, contact: Contact | None, present: Mapping[str, float],
                forces: Mapping[str, float] | None) -> list[Touch]:
        """The touches confirmed now, in finger order (a finger touched earlier in the same call
        counts as stopped at contact for the next)."""
        s = self.s
        out: list[Touch] = []
        for f in self.fingers:
            if f in self.touched or contact is None:
                continue
            overlap = contact.overlap_px(f)
            if overlap <= s.overlap_px:
                continue
            force_n = float(forces.get(f, 0.0)) if forces else None
            pressed = force_n is not None and self.pressed_frames[f] >= s.force_frames
            pushing = force_n is not None and self.partner_frames[f] >= s.force_frames
            pushed_back = s.pushback_closure > 0 and any(
                present[t] < c - s.pushback_closure for t, c in self.touched.items() if t != f)
            if pressed or pushing or pushed_back or self._stalled(f):
                self.touched[f] = present[f]
                if force_n is not None:
                    self.touch_force_n[f] = force_n
                by = ("force" if pressed else "partner force" if pushing
                      else "partner pushed back" if pushed_back else "stall")
                out.append(Touch(f, present[f], int(overlap), by, force_n))
        return out

    def closing_command(self, elapsed_s: float, speed_per_s: float, max_closure: float,
                        present: dict[str, float] | None = None, max_lead: float = 0.0) -> PerFinger:
        """Touched fingers stay at their contact closure (the squeeze decides the force); the others
        close on from where they started at `speed_per_s`, up to `max_closure`, and with `max_lead`
        at most that far ahead of their `present` closure (a finger held back, a fingertip dragging
        on the table, would otherwise spring forward by the whole lead once free and strike the item)."""
        out = {}
        for f in self.fingers:
            if f in self.touched:
                out[f] = self.touched[f]
                continue
            c = min(max_closure, self.start_closure[f] + speed_per_s * elapsed_s)
            if max_lead > 0 and present is not None:
                c = min(c, present[f] + max_lead)
            out[f] = c
        return PerFinger(out)

    def _stalled(self, finger: str) -> bool:
        """Stopped closing over the last stall_frames frames, after having closed at all: a finger
        that is only starting to move (accelerating from rest) has not been stopped by anything."""
        n = self.s.stall_frames
        h = self.history[finger]
        return n == 0 or (len(h) > n and h[-1] - h[0] <= self.s.stall_closure
                          and h[-1] - self.start_closure[finger] > self.s.stall_closure)
