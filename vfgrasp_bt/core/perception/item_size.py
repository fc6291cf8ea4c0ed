"""An item's size in the hand frame from one RGB-D frame, the empty scene's depth and the camera's
mount on the hand: width along the closing axis, depth across the fingers, height above the table
and volume, in mm.

The camera in the cell looks at the fingertips obliquely (the simulated mount sits ~52 degrees off
vertical), so depth differences along the optical axis are not heights: every item pixel and the
table behind it are deprojected into the hand frame (x along the closing axis, y across the
fingers, z up) and measured there. An oblique camera does not see the item's far side: its
extent across the fingers and its volume take the item as mirror-symmetric about its top (the
across-finger position of its highest points), which holds for the round, boxy and flat items of
a food line. The volume is a height map on a grid in the hand's x-y plane (the tallest point per
cell above the table), a hidden cell taking its mirror image's height.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from vfgrasp_bt.core.types import Frame, Intrinsics

ROUND_CAP_SHARE = 0.6   # highest points over less than this share of the seen extent: a round item


class Mount(Protocol):
    def pixels_to_hand_mm(self, intrinsics: Intrinsics, uv: np.ndarray, z_m: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class ItemSize:
    """Extents (robust quantiles) in the hand frame, mm; volume mm^3; how many pixels measured it."""

    width_mm: float
    depth_mm: float
    height_mm: float
    volume_mm3: float
    table_z_mm: float
    points: int


def item_size(frame: Frame, mask: np.ndarray, roi: tuple[int, int, int, int], background_depth_m: np.ndarray,
              mount: Mount, quantile: float = 0.005, cell_mm: float = 2.0, min_points: int = 30) -> ItemSize | None:
    """The item under `mask` (inside `roi` = x0, y0, x1, y1 of the frame) measured in the hand frame,
    or None when too few of its pixels (or of the table behind them) have depth."""
    x0, y0, x1, y1 = roi
    inside = np.asarray(mask) > 0
    z = frame.depth[y0:y1, x0:x1].astype(float) * frame.depth_scale_m
    bg = np.asarray(background_depth_m, dtype=float)[y0:y1, x0:x1]
    rows, cols = np.nonzero(inside & (z > 0))
    table_rows, table_cols = np.nonzero(inside & (bg > 0))
    if rows.size < min_points or table_rows.size < min_points:
        return None
    uv = np.column_stack([cols + x0, rows + y0]).astype(float)
    item = mount.pixels_to_hand_mm(frame.intrinsics, uv, z[rows, cols])
    table_uv = np.column_stack([table_cols + x0, table_rows + y0]).astype(float)
    table = mount.pixels_to_hand_mm(frame.intrinsics, table_uv, bg[table_rows, table_cols])
    table_z = float(np.median(table[:, 2]))
    lo, hi = quantile, 1.0 - quantile
    top_z = float(np.quantile(item[:, 2], hi))
    height = max(0.0, top_z - table_z)
    # pixels of the mask at table level (its edge bleeding onto the table, shadows) are not the item
    raised = item[item[:, 2] - table_z > max(1.5, 0.08 * height)]
    if len(raised) >= min_points:
        item = raised
    y_lo, y_hi = float(np.quantile(item[:, 1], lo)), float(np.quantile(item[:, 1], hi))
    width = float(np.quantile(item[:, 0], hi) - np.quantile(item[:, 0], lo))
    # Is the far side seen? A flat top (a box, a disc, a lying sausage's ridge) is highest over most
    # of the seen extent across the fingers; a round item only over a small cap, and an oblique
    # camera sees its near half: then mirror the item about the cap's middle.
    near_top = item[item[:, 2] >= top_z - max(0.5, 0.02 * height)]
    cap = float(np.quantile(near_top[:, 1], hi) - np.quantile(near_top[:, 1], lo))
    mirror_y: float | None = None
    depth = y_hi - y_lo
    if cap < ROUND_CAP_SHARE * depth:
        mirror_y = float(np.median(near_top[:, 1]))
        depth = max(depth, 2.0 * max(mirror_y - y_lo, y_hi - mirror_y))
    volume = _volume_mm3(item, table_z, mirror_y, cell_mm)
    return ItemSize(width, depth, height, volume, table_z, int(rows.size))


def _volume_mm3(points_mm: np.ndarray, table_z_mm: float, mirror_y_mm: float | None, cell_mm: float) -> float:
    """Sum over a cell_mm grid of the tallest point's height above the table times the cell area;
    a cell nothing was seen in takes the height of its mirror image about y = mirror_y_mm."""
    heights = np.clip(points_mm[:, 2] - table_z_mm, 0.0, None)
    if mirror_y_mm is None:
        mirror_y_mm = float(points_mm[:, 1].max()) + 10.0 * cell_mm   # mirrors onto cells of their own
        heights_of_mirror = np.zeros_like(heights)
    else:
        heights_of_mirror = heights
    mirrored = points_mm[:, :2] * np.array([1.0, -1.0]) + np.array([0.0, 2.0 * mirror_y_mm])
    cells = np.floor(np.vstack([points_mm[:, :2], mirrored]) / cell_mm).astype(np.int64)
    cells -= cells.min(axis=0)
    key = cells[:, 0] * (int(cells[:, 1].max()) + 1) + cells[:, 1]
    n = len(heights)
    seen = np.zeros(int(key.max()) + 1)
    mirror = np.zeros_like(seen)
    np.maximum.at(seen, key[:n], heights)
    np.maximum.at(mirror, key[n:], heights_of_mirror)
    seen_cells = np.zeros(seen.shape, dtype=bool)
    seen_cells[key[:n]] = True
    tallest = np.where(seen_cells, seen, mirror)
    return float(tallest.sum() * cell_mm * cell_mm)

