"""item_size on ray-cast depth images: an oblique eye-in-hand camera over a box and a sphere."""

from __future__ import annotations

import numpy as np
import pytest

from vfgrasp_bt.core.camera_mount import CameraInHand
from vfgrasp_bt.core.perception.item_size import item_size
from vfgrasp_bt.core.types import Frame, Intrinsics

MOUNT = CameraInHand((0.0, -95.0, 75.0), (0.0, 0.0, 0.0))   # the simulated cell's mount
INTR = Intrinsics(424, 240, 215.0, 215.0, 211.5, 119.5)
TABLE_Z = -16.0   # the TCP 16 mm above the table
SCALE = 1e-4


def rays() -> tuple[np.ndarray, np.ndarray]:
    """Per pixel: the ray's direction in the hand frame (unit z along the optical axis) and the origin."""
    v, u = np.mgrid[0:INTR.height, 0:INTR.width].astype(float)
    cam = np.stack([(u - INTR.ppx) / INTR.fx, (v - INTR.ppy) / INTR.fy, np.ones_like(u)], axis=-1)
    return cam @ MOUNT.rotation().T, np.asarray(MOUNT.position_mm)


def depth_image(hit_t: np.ndarray) -> np.ndarray:
    """Ray parameters (mm along rays whose optical-axis component is 1) -> uint16 depth."""
    return np.round(hit_t / 1000.0 / SCALE).astype(np.uint16)


def table_t(d: np.ndarray, o: np.ndarray) -> np.ndarray:
    return (TABLE_Z - o[2]) / d[..., 2]


def box_t(d, o, centre, size):
    lo, hi = np.subtract(centre, np.divide(size, 2)), np.add(centre, np.divide(size, 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - o) / d, (hi - o) / d
    near, far = np.minimum(t1, t2).max(axis=-1), np.maximum(t1, t2).min(axis=-1)
    return np.where((near <= far) & (near > 0), near, np.inf)


def sphere_t(d, o, centre, radius):
    oc = o - np.asarray(centre)
    a = np.sum(d * d, axis=-1)
    b = 2 * np.sum(d * oc, axis=-1)
    c = float(oc @ oc) - radius ** 2
    disc = b * b - 4 * a * c
    t = (-b - np.sqrt(np.clip(disc, 0, None))) / (2 * a)
    return np.where(disc > 0, t, np.inf)


def scene(item_t):
    d, o = rays()
    bg_t = table_t(d, o)
    t = np.minimum(bg_t, item_t(d, o))
    depth = depth_image(t)
    mask = (t < bg_t - 1e-6).astype(np.uint8) * 255
    frame = Frame(np.zeros((INTR.height, INTR.width, 3), np.uint8), depth, SCALE, INTR, 0.0, 0)
    return frame, mask, depth_image(bg_t).astype(float) * SCALE


def test_a_box_is_measured_in_the_hand_frame():
    frame, mask, bg = scene(lambda d, o: box_t(d, o, (4.0, 2.0, TABLE_Z + 17.5), (50.0, 50.0, 35.0)))
    size = item_size(frame, mask, (0, 0, INTR.width, INTR.height), bg, MOUNT)
    assert size is not None
    assert size.table_z_mm == pytest.approx(TABLE_Z, abs=0.2)
    assert size.height_mm == pytest.approx(35.0, abs=1.0)
    assert size.width_mm == pytest.approx(50.0, rel=0.06)
    assert size.depth_mm == pytest.approx(50.0, rel=0.06)
    assert size.volume_mm3 == pytest.approx(50 * 50 * 35, rel=0.12)


def test_a_sphere_is_mirrored_about_its_top_for_the_hidden_far_side():
    r = 15.0
    frame, mask, bg = scene(lambda d, o: sphere_t(d, o, (0.0, 0.0, TABLE_Z + r), r))
    size = item_size(frame, mask, (0, 0, INTR.width, INTR.height), bg, MOUNT)
    assert size is not None
    assert size.height_mm == pytest.approx(30.0, abs=1.0)
    assert size.depth_mm == pytest.approx(30.0, rel=0.1), "the hidden far half is mirrored"
    assert size.volume_mm3 == pytest.approx(4 / 3 * np.pi * r ** 3, rel=0.35)


def test_too_few_pixels_give_none():
    frame, mask, bg = scene(lambda d, o: box_t(d, o, (0.0, 0.0, TABLE_Z + 1.0), (1.0, 1.0, 2.0)))
    assert item_size(frame, mask, (0, 0, INTR.width, INTR.height), bg, MOUNT) is None
