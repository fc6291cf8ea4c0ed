"""The place check: after the release, does the item stand where it was set down, still and clear
of the hand? Pure.

The eye-in-hand camera sees the item between the fingers while it is carried and, once the hand
has let go and risen a little, below the fingertips with the table around it. Each view's depth
points go into the world (the hand frame of `vfgrasp_bt.core.camera_mount` turned by the arm's r
and moved to its position): the centre of the item's top cap (the part an oblique camera sees
whole, as in `item_position.across_centre_mm`), its top and its lowest seen points. `judge_place`
compares the views after the rise with where the item was while carried at the place pose and
with how high it stood just after the release (an item still held by a finger rises with it) and
with how high it was as the fingers began to let it go (an item let go above the table fell).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vfgrasp_bt.core.camera_mount import CameraInHand
from vfgrasp_bt.core.perception.geometry import top_cap_mm
from vfgrasp_bt.core.perception.segmentation import ObjectObservation
from vfgrasp_bt.core.types import Frame, Pose

MIN_POINTS = 10        # fewer depth points on the item: it is not measured
CAP_SHARE = 0.3        # the top cap: depth points within this share of the item's height from its top


@dataclass(frozen=True)
class ItemSpot:
    """Where an item is, in mm (the world, or the hand frame for a carried item): the centre of its
    top cap (x, y), its top and its lowest seen point (z), from `points` depth points."""

    x_mm: float
    y_mm: float
    top_mm: float
    bottom_mm: float
    points: int

    def horizontal_mm(self, other: ItemSpot) -> float:
        return math.hypot(self.x_mm - other.x_mm, self.y_mm - other.y_mm)


def to_world(spot: ItemSpot, arm: Pose) -> ItemSpot:
    """A hand-frame spot in the world: turned by the arm's r, moved to its position."""
    r = math.radians(arm.r_deg)
    c, s = math.cos(r), math.sin(r)
    return ItemSpot(arm.x_mm + c * spot.x_mm - s * spot.y_mm, arm.y_mm + s * spot.x_mm + c * spot.y_mm,
                    arm.z_mm + spot.top_mm, arm.z_mm + spot.bottom_mm, spot.points)


def item_spot(frame: Frame, obj: ObjectObservation, mount: CameraInHand) -> ItemSpot | None:
    """The item's spot in the hand frame from its depth points; None with too few of them."""
    found = top_cap_mm(frame, obj, mount, CAP_SHARE, low_percentile=5.0, min_points=MIN_POINTS)
    if found is None:
        return None
    cap, low_z, top_z, n = found
    (x_lo, y_lo), (x_hi, y_hi) = np.percentile(cap[:, :2], [2.0, 98.0], axis=0)
    return ItemSpot(float((x_lo + x_hi) / 2.0), float((y_lo + y_hi) / 2.0), top_z, low_z, n)


@dataclass(frozen=True)
class PlaceCheckSettings:
    """`verify_place`'s thresholds (its parameters of the same names)."""

    tolerance_mm: float   # farthest the item may stand from where it was carried, seen from the place pose
    drift_mm: float       # farthest it may have moved between the release and the views after the rise
    still_mm: float       # it moved less than this over the views: not rolling, sliding or falling
    rise_mm: float        # how far the hand rose: an item that rose half of it went with the hand
    fall_mm: float        # its top stands lower than this below where it was as the fingers began to open: it fell
    upright_mm: float     # its top stands higher than this above where it would lying as picked: on its side


@dataclass(frozen=True)
class PlaceVerdict:
    """The check's outcome: whether the item is placed, why not, and what was measured."""

    ok: bool
    reason: str
    values: dict[str, float | int | None]


def judge_place(held: ItemSpot, released: ItemSpot | None, released_at: Pose, views: Sequence[ItemSpot | None],
                s: PlaceCheckSettings, let_go: ItemSpot | None = None,
                lying_top_mm: float | None = None) -> PlaceVerdict:
    """Whether the item stands where it was carried: `held` (hand frame, as the place began),
    `released` (hand frame, just after the release with the hand still at `released_at`: the same
    view as while carried; None: not measured) and the views after the hand rose (world; None: not
    measured in that frame). Where it stands is judged from the release view (a view from higher
    up sees more of a large item, and its parts' centre moves); the views after the rise say that
    it stayed there (`drift_mm`), is still, and did not rise with the hand. `let_go` (world; None: not
    measured) is where the item was as the fingers began to let it go: standing more than `fall_mm`
    lower now, it was let go above the table and fell. `lying_top_mm` (world; None: not known) is
    how high its top would stand lying as it lay when picked: more than `upright_mm` higher, it
    stands on its side (or on something else), not as it was picked."""
    seen = [v for v in views if v is not None]
    values: dict[str, float | int | None] = {"views": len(views), "seen": len(seen)}
    if not seen:
        return PlaceVerdict(False, "the item is not seen below the hand after the release", values)
    last, first = seen[-1], seen[0]
    moved = max(last.horizontal_mm(first), abs(last.top_mm - first.top_mm))
    values.update(moved_mm=round(moved, 2), x_mm=round(last.x_mm, 2), y_mm=round(last.y_mm, 2),
                  top_mm=round(last.top_mm, 2), points=last.points)
    if released is not None:
        offset = released.horizontal_mm(held)
        before = to_world(released, released_at)
        drift = last.horizontal_mm(before)
        rose = last.top_mm - before.top_mm
        values.update(offset_mm=round(offset, 2), drift_mm=round(drift, 2), rose_mm=round(rose, 2))
        if rose > 0.5 * s.rise_mm:
            return PlaceVerdict(False, f"the item rose {rose:.1f} mm with the hand (it rose {s.rise_mm:g} mm): "
                                       f"still held by a finger", values)
    else:
        offset = last.horizontal_mm(to_world(held, released_at))
        drift = 0.0
        values["offset_mm"] = round(offset, 2)
    if let_go is not None:
        fell = let_go.top_mm - last.top_mm
        values["fell_mm"] = round(fell, 2)
        if fell > s.fall_mm:
            return PlaceVerdict(False, f"the item fell {fell:.1f} mm when it was let go (at most {s.fall_mm:g} mm): "
                                       f"released above the table", values)
    if lying_top_mm is not None:
        above = last.top_mm - lying_top_mm
        values["above_lying_mm"] = round(above, 2)
        if above > s.upright_mm:
            return PlaceVerdict(False, f"the item's top stands {above:.1f} mm above where it would lying as it was "
                                       f"picked (at most {s.upright_mm:g} mm): it stands on its side", values)
    if moved > s.still_mm:
        return PlaceVerdict(False, f"the item moved {moved:.1f} mm while it was watched (at most {s.still_mm:g} mm): "
                                   f"it is rolling, sliding or falling", values)
    if offset > s.tolerance_mm:
        return PlaceVerdict(False, f"the item stands {offset:.1f} mm from where it was carried (at most "
                                   f"{s.tolerance_mm:g} mm)", values)
    if drift > s.drift_mm:
        return PlaceVerdict(False, f"the item moved {drift:.1f} mm after the release (at most {s.drift_mm:g} mm)",
                            values)
    return PlaceVerdict(True, f"the item stands {offset:.1f} mm from where it was carried", values)
