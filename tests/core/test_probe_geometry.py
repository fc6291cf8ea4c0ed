"""probe_geometry: the probed item's size from depth, the pads' gap in the image, the width per measure."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vfgrasp_bt.core.perception.item_size import ItemSize
from vfgrasp_bt.core.perception.synthetic import SyntheticScene
from vfgrasp_bt.core.probe_geometry import ItemDims, PadGapGauge, compression_width_mm, item_dims

NOMINAL = (50.0, 50.0, 40.0)


def top_view(item_depth_mm=200, table_depth_mm=250):
    """A camera looking down (fx = fy = 400 px) at a 40 x 20 px item 200 mm away, the table 250 mm away."""
    depth = np.full((240, 320), table_depth_mm, np.uint16)
    depth[100:120, 100:140] = item_depth_mm
    frame = SimpleNamespace(depth=depth, depth_scale_m=0.001, intrinsics=SimpleNamespace(fx=400.0, fy=400.0))
    obs = SimpleNamespace(mask=np.ones((20, 40), np.uint8), roi=(100, 100, 140, 120))
    return frame, obs, np.full((240, 320), table_depth_mm / 1000.0)


def test_the_size_from_depth_against_the_empty_scene():
    frame, obs, background = top_view()
    dims = item_dims(NOMINAL, None, frame, obs, background, None)
    # 40 px x 0.5 mm/px at 200 mm; 20 rows; 50 mm above the table; 800 px of 0.25 mm^2 x 50 mm
    assert (dims.width_mm, dims.depth_mm, dims.height_mm) == pytest.approx((20.0, 10.0, 50.0))
    assert dims.volume_mm3 == pytest.approx(10000.0) and dims.mass_g == pytest.approx(10.0)
    assert dims.source == "image"
    no_table = item_dims(NOMINAL, None, frame, obs, None, None)
    assert no_table.height_mm == 40.0 and no_table.volume_mm3 is None and no_table.source == "image"


def test_a_measured_size_wins_and_without_a_view_the_nominal_one_stands():
    frame, obs, background = top_view()
    measured = ItemSize(30.0, 20.0, 10.0, 4000.0, 0.0, 500)
    assert item_dims(NOMINAL, measured, frame, obs, background, None) == ItemDims(30.0, 20.0, 10.0, 4000.0,
                                                                                  "hand frame")
    assert item_dims(NOMINAL, None, None, obs, background, None) == ItemDims(*NOMINAL)
    no_depth, _, _ = top_view(item_depth_mm=0)
    nominal = item_dims(NOMINAL, None, no_depth, obs, background, None)
    assert nominal == ItemDims(*NOMINAL) and nominal.mass_g == pytest.approx(50 * 50 * 40 / 1000 * np.pi / 6)


def test_the_pads_gap_keeps_the_first_frames_scale():
    scene = SyntheticScene(width=848, height=480, seed=7)
    gauge = PadGapGauge()
    gaps = [gauge.measure(scene.render({"left": c, "right": c}, index=0, timestamp_s=0.0), None)
            for c in (0.2, 0.25, 0.3)]
    scale = gauge.mm_per_px
    assert scale is not None and gauge.pad_rows is not None
    # the synthetic fingers move 50 mm per unit closure each: 5 mm less gap per 0.05 closure
    assert np.diff(gaps) == pytest.approx([-5.0, -5.0], abs=1.0)
    assert gauge.measure(None, None) is None and gauge.mm_per_px == scale


def test_the_width_by_measure():
    frame, obs, _ = top_view()
    gauge = PadGapGauge()
    assert compression_width_mm("travel", frame, obs, gauge) is None
    assert compression_width_mm("width", frame, obs, gauge) == pytest.approx(20.0)
    assert compression_width_mm("width", None, obs, gauge) is None
    assert compression_width_mm("image", None, None, gauge) is None
