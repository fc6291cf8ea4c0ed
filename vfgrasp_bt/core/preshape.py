"""How the fingers meet an item: at the grasp pose, or low with pre-shaped fingers. Pure.

A low convex item (a curved chip) that the pads meet above its equator is wedged out downward
(the contact normal points below the horizontal by more than the friction angle) and creeps out of
the grip in the carry; the fingers of an underactuated hand curl up as they close, so at the
generic grasp height a closed hand's pads sit higher than open ones. Pre-shaped (the fingertips
lifted clear of the table, the pads tilted inward) and lower, the converging pads meet such an
item under its equator and carry it from below. Only flat items qualify: the slope of a convex
item's surface normal a given height above its equator grows with (width / height)^2, so a flat
item is wedged out where a round one of the same height holds, and a round one is better taken
at the generic height.
"""

from __future__ import annotations

from dataclasses import dataclass

from vfgrasp_bt.core.perception.item_size import ItemSize


@dataclass(frozen=True)
class Preshape:
    """The chosen approach (`/grasp/preshape`): low or not, the fingers' pre-shape closure, the
    height change (mm) from the grasp pose and the set-down opening speed (1/s) for `place`.
    `regrasp`, `place` and `release` open no further than `closure` (wider, the pre-shaped
    fingertips would push into the table)."""

    low: bool = False
    closure: float = 0.0
    dz_mm: float = 0.0
    set_down_speed_per_s: float = 0.0


def why_not_low(size: ItemSize, low_below_mm: float, flat_below: float, preshape_gap_mm: float,
                clearance_mm: float) -> str:
    """Why the item is taken at the grasp pose ('' when it is taken low): low approaches off
    (`low_below_mm` 0), too high, not flat (height / width at least `flat_below`), or too wide for
    the pre-shaped fingers (its width plus `clearance_mm` per side over `preshape_gap_mm`)."""
    if low_below_mm <= 0:
        return "low approaches are off (low_below_mm 0)"
    if size.height_mm >= low_below_mm:
        return f"the item is {size.height_mm:.0f} mm high (low ones are under {low_below_mm:g} mm)"
    if size.height_mm >= flat_below * size.width_mm:
        return (f"the item is not flat ({size.height_mm:.0f} mm high, {size.width_mm:.0f} mm wide: low ones "
                f"flatter than {flat_below:g} are taken low)")
    room = preshape_gap_mm - 2 * clearance_mm
    if size.width_mm > room:
        return (f"the item is {size.width_mm:.0f} mm wide: too wide for the pre-shaped fingers "
                f"({preshape_gap_mm:g} mm less {clearance_mm:g} mm per side)")
    return ""
