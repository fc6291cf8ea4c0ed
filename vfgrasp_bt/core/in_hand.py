"""In-hand shift geometry (`in_hand_shift`): moving a held item sideways by differential finger motion. Pure.

One finger advances while the other retreats by the same travel, so the item rolls along with the
pads and the squeeze is unchanged. The shift is measured from the image (the item's centroid along
the closing axis at its median depth) or, without one, from the fingers' closures times the
fingertip travel per unit closure, which is also the gain from millimetres to closure offsets.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from vfgrasp_bt.core.perception.geometry import object_depth_pixels
from vfgrasp_bt.core.types import PerFinger


def object_x_mm(frame: Any, obj: Any) -> float | None:
    """The object's centroid along image x (the closing axis) in mm from the principal point, at
    the object's median depth; None when the object or a valid depth under it is missing."""
    if frame is None or obj is None:
        return None
    _, z = object_depth_pixels(frame, obj)
    if not z.size:
        return None
    return float((obj.centroid_px[0] - frame.intrinsics.ppx) * float(np.median(z)) / frame.intrinsics.fx * 1000.0)


def closure_shift_mm(start: Mapping[str, float], now: Mapping[str, float], fingers: Sequence[str],
                     travel_mm_per_closure: float) -> float:
    """The item's displacement towards the second (right) finger from the closures since `start`:
    half the fingers' differential travel."""
    left, right = fingers
    d_left = now[left] - start[left]
    d_right = now[right] - start[right]
    return 0.5 * (d_left - d_right) * travel_mm_per_closure


def shift_offsets(offset0: Mapping[str, float], shift_mm: float, fingers: Sequence[str],
                  travel_mm_per_closure: float) -> PerFinger:
    """Closure offsets per finger that move the item `shift_mm` towards the right finger, on top of
    the offsets `offset0` in force when the move began."""
    dc = shift_mm / travel_mm_per_closure
    left, right = fingers
    return PerFinger({left: offset0.get(left, 0.0) + dc, right: offset0.get(right, 0.0) - dc})


def shift_rate_mm_s(error_mm: float, gain_per_s: float, speed_mm_s: float) -> float:
    """The commanded shift speed: proportional to the remaining error, at most `speed_mm_s` either way."""
    return max(-speed_mm_s, min(speed_mm_s, gain_per_s * error_mm))
