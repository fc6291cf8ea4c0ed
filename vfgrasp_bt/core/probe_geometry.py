"""What the stiffness probe measures in the image and in depth. Pure.

- `item_dims`: the probed item's width (closing axis), depth and height in mm and its volume,
  for the contact geometry (E = k L / A) and the mass a hold must carry: the size `approach`
  measured in the hand frame before the hand moved, else from this frame against the empty
  scene's depth, else the nominal size.
- `PadGapGauge`: the gap between the pads in the image (mm), on the scale of the first frame it
  measured, for a compression measured at the contact rather than by finger travel.
- `compression_width_mm`: one sample's width by the probe's chosen measure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vfgrasp_bt.core import stiffness as S
from vfgrasp_bt.core.perception.geometry import object_width_mm
from vfgrasp_bt.core.perception.item_size import ItemSize, Mount, item_size
from vfgrasp_bt.core.perception.pads import contact_gap, contact_rows, measure_pad_gap


@dataclass(frozen=True)
class ItemDims:
    """The probed item's size (mm) and volume (mm^3, None when not measured), and where they came
    from: `nominal` (the recipe's), `image` (this frame's depth) or `hand frame` (the camera's mount)."""

    width_mm: float
    depth_mm: float
    height_mm: float
    volume_mm3: float | None = None
    source: str = "nominal"

    @property
    def mass_g(self) -> float:
        """From the volume (water's density) when measured, else from the bounding box."""
        return (self.volume_mm3 / 1000.0 if self.volume_mm3
                else S.estimate_mass_g(self.width_mm, self.depth_mm, self.height_mm))


def item_dims(nominal_mm: Sequence[float], measured: ItemSize | None, frame: Any, obs: Any,
              background_depth_m: np.ndarray | None, mount: Mount | None) -> ItemDims:
    """The item's size: `measured` (by `approach`, in the hand frame, before the hand moved and the
    background stopped matching the view), else from `frame` and the object observation `obs`
    (through the camera's `mount` when known: depth along an oblique optical axis is not height),
    else `nominal_mm` (width, depth, height)."""
    w, d, h = (float(v) for v in nominal_mm)
    if measured is not None:
        return ItemDims(measured.width_mm, measured.depth_mm, measured.height_mm, measured.volume_mm3, "hand frame")
    if frame is None or obs is None:
        return ItemDims(w, d, h)
    if mount is not None and background_depth_m is not None:
        size = item_size(frame, obs.mask, obs.roi, background_depth_m, mount)
        if size is not None and size.height_mm > 1.0:
            return ItemDims(size.width_mm, size.depth_mm, size.height_mm, size.volume_mm3, "hand frame")
    width = object_width_mm(frame, obs)
    x0, y0, x1, y1 = obs.roi
    inside = obs.mask > 0
    depth_all = frame.depth[y0:y1, x0:x1].astype(float) * frame.depth_scale_m
    depth = depth_all[inside]
    depth = depth[depth > 0]
    if width is None or depth.size == 0:
        return ItemDims(w, d, h)
    z_m = float(np.median(depth))
    rows = np.flatnonzero(inside.any(axis=1))
    d = float(rows.size) * z_m / frame.intrinsics.fy * 1000.0
    volume: float | None = None
    if background_depth_m is not None:
        bg = np.asarray(background_depth_m, dtype=float)[y0:y1, x0:x1]
        table = bg[inside]
        table = table[table > 0]
        if table.size:
            # the camera looks down: the table's depth minus the object's top (a low quantile)
            h_mm = (float(np.median(table)) - float(np.quantile(depth, 0.05))) * 1000.0
            if h_mm > 1.0:
                h = h_mm
            valid = inside & (depth_all > 0) & (bg > 0)
            z = depth_all[valid]
            heights = (bg[valid] - z) * 1000.0
            area = (z * 1000.0 / frame.intrinsics.fx) * (z * 1000.0 / frame.intrinsics.fy)
            # pixels hidden by the fingers count at the median height of the visible ones
            seen = S.volume_mm3(heights, area)
            share = max(float(valid.sum()) / max(1.0, float(inside.sum())), 0.5)
            volume = seen / share
    return ItemDims(width, d, h, volume, "image")


class PadGapGauge:
    """The pads' gap in the image in mm, on the mm scale of the first frame measured. With the item
    seen: at each pad's contact band, found again in every frame (a pad that tilts about its contact
    or an item that rides up between the converging pads moves the contact off fixed rows). Without
    it: over the rows the first frame found (the fingertips)."""

    def __init__(self) -> None:
        self.mm_per_px: float | None = None
        self.pad_rows: tuple[int, int] | None = None

    def measure(self, frame: Any, obs: Any) -> float | None:
        """The gap in mm, or None when this frame does not show it (or no scale is known yet)."""
        if frame is None:
            return None
        split = float(obs.centroid_px[0]) if obs is not None else float(frame.intrinsics.ppx)
        if obs is not None:
            return self._in_mm(contact_gap(frame, obs.full_mask(frame.color_bgr.shape), split))
        if self.pad_rows is None:
            self.pad_rows = contact_rows(frame.color_bgr, None, split)
            if self.pad_rows is None:
                return None
        return self._in_mm(measure_pad_gap(frame, split, self.pad_rows))

    def _in_mm(self, gap: Any) -> float | None:
        """A measured gap (`gap_px`, `mm_per_px`) in mm on the first frame's scale."""
        if gap is None:
            return None
        if self.mm_per_px is None:
            if gap.mm_per_px is None:
                return None
            self.mm_per_px = gap.mm_per_px
        return gap.gap_px * self.mm_per_px


def compression_width_mm(measure: str, frame: Any, obs: Any, gauge: PadGapGauge) -> float | None:
    """The width whose shrinking is the compression: the pads' gap (`image`), the item's width from
    depth (`width`); None for `travel` (the fingers' closures measure it) or when not seen."""
    if measure == "image":
        return gauge.measure(frame, obs)
    if measure != "width" or frame is None or obs is None:
        return None
    return object_width_mm(frame, obs)


class StrainWatch:
    """The item's compression between the pads since the first width measured (or a given
    `width0_mm`, a stage before's): 1 - width / width0, the width from the pads' gap in the image
    (`image`) or the item's width from depth (`width`) (see `compression_width_mm`). `update` gives
    the strain so far (0 at the baseline), or None while no width is measured."""

    def __init__(self, measure: str, width0_mm: float | None = None):
        if measure not in ("image", "width"):
            raise ValueError(f"a strain watch measures `image` or `width`, not {measure!r}")
        self.measure = measure
        self.gauge = PadGapGauge()
        self.width0_mm = width0_mm   # None: the first width measured
        self.strain = 0.0

    def update(self, frame: Any, obs: Any) -> float | None:
        width = compression_width_mm(self.measure, frame, obs, self.gauge)
        if width is None or width <= 0.0:
            return None
        if self.width0_mm is None:
            self.width0_mm = width
        self.strain = max(self.strain, 1.0 - width / self.width0_mm)
        return self.strain
