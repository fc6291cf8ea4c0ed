"""Camera test helpers: synthetic frames injected through librealsense's software device.

`record_synthetic` writes frames with `drivers.realsense.record_frames` (software device +
rs.recorder) so the playback driver runs the whole librealsense path with no camera attached.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drivers.realsense import record_frames
from vfgrasp_bt.core.types import Frame, Intrinsics

INTRINSICS = Intrinsics(64, 48, 50.0, 50.0, 31.5, 23.5)


def synthetic_frame(i: int, intrinsics: Intrinsics = INTRINSICS, depth_scale_m: float = 1e-4) -> Frame:
    """Frame `i`: blue channel = i, a marker pixel, depth 1000 + i units with a hole at (2, 3)."""
    h, w = intrinsics.height, intrinsics.width
    color = np.zeros((h, w, 3), np.uint8)
    color[..., 0] = i % 256
    color[5, 7] = (1, 2, 3)
    depth = np.full((h, w), 1000 + i, np.uint16)
    depth[2, 3] = 0
    return Frame(color, depth, depth_scale_m, intrinsics, timestamp_s=i / 30.0, index=i)


def record_synthetic(path: Path, n: int = 12, depth_scale_m: float = 1e-4) -> Path:
    assert record_frames((synthetic_frame(i, depth_scale_m=depth_scale_m) for i in range(n)), path) == n
    return path
