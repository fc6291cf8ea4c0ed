"""Rendered depth agrees with the model's geometry; the intrinsics deproject back to 3D."""

from __future__ import annotations

import numpy as np
import pytest

from drivers.sim.catalogue import Appearance, DamageLimits, ObjectSpec, Placement
from drivers.sim.devices import DEPTH_SCALE_M
from tests.drivers.sim.conftest import lower_and_feed, new_cell, run_frames
from vfgrasp_bt.core.types import HAND_APPEARANCE

SPHERE = ObjectSpec(name="ball", shape="ellipsoid", size_mm=(40.0, 40.0, 40.0), mass_g=30.0,
                    appearance=Appearance(((40, 160, 60),), None), friction=0.5,
                    damage=DamageLimits(100.0), placement=Placement())


def _camera_point(world, p_world: np.ndarray) -> np.ndarray:
    pos, rot = world.camera_pose()
    return rot.T @ (p_world - pos)


@pytest.mark.parametrize("resolution", ["424x240", "640x480", "848x480"])
def test_table_plane_depth_and_deprojection(resolution):
    cell = new_cell(SPHERE, resolution=resolution)
    try:
        frame = cell.camera.read(1.0)
        world = cell.truth.world
        pos, rot = world.camera_pose()
        intr = frame.intrinsics
        h, w = frame.shape
        depth = frame.depth_m()
        errors = []
        for v in range(h // 2, h, h // 12):
            for u in range(w // 8, w - w // 8, w // 8):
                ray = rot @ np.array([(u - intr.ppx) / intr.fx, (v - intr.ppy) / intr.fy, 1.0])
                z_true = -pos[2] / ray[2]            # ray hits the table plane z = 0
                if depth[v, u] > 0 and world.segment()[v, u] == 1:
                    errors.append(abs(depth[v, u] - z_true))
                    p = rot @ np.array(intr.deproject(u, v, float(depth[v, u]))) + pos
                    assert abs(p[2]) < 0.002, f"deprojected table point at z {p[2] * 1000:.1f} mm"
        assert len(errors) > 10
        assert max(errors) < 0.002
        assert frame.depth_scale_m == DEPTH_SCALE_M and frame.depth.dtype == np.uint16
    finally:
        cell.close()


def test_sphere_depth_and_a_known_point_deprojects_back():
    cell = new_cell(SPHERE)
    try:
        lower_and_feed(cell)
        run_frames(cell, 10)
        world = cell.truth.world
        frame = cell.camera.read(1.0)
        centre = np.array(world.data.xpos[world.object_body])
        pc = _camera_point(world, centre)
        radius = 0.02
        intr = frame.intrinsics
        u, v = intr.project(*pc)
        # the ray through the pixel nearest the centre's image hits the sphere's front surface
        ui, vi = round(u), round(v)
        d = np.array([(ui - intr.ppx) / intr.fx, (vi - intr.ppy) / intr.fy, 1.0])
        b = d @ pc
        z_true = (b - np.sqrt(b * b - (d @ d) * (pc @ pc - radius * radius))) / (d @ d)
        z = frame.depth_m()[vi, ui]
        assert z == pytest.approx(z_true, abs=0.001)
        point = np.array(intr.deproject(ui, vi, float(z)))
        assert np.linalg.norm(point - z_true * d) < 0.001
        assert abs(np.linalg.norm(point - pc) - radius) < 0.001
        # the silhouette is centred on the projected centre (principal point sign, focal length)
        ys, xs = np.nonzero(world.segment() == 3)
        assert abs(xs.mean() - u) < 1.0 and abs(ys.mean() - v) < 1.5
        r_px = intr.fx * radius / np.linalg.norm(pc)
        assert (xs.max() - xs.min()) / 2 == pytest.approx(r_px, rel=0.08)
    finally:
        cell.close()


def test_hand_colour_and_fingers_on_their_sides():
    import cv2

    cell = new_cell(SPHERE)
    try:
        frame = cell.camera.read(1.0)
        hsv = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2HSV)
        mask = cv2.inRange(hsv, np.array(HAND_APPEARANCE.hsv_low), np.array(HAND_APPEARANCE.hsv_high))
        labels = cell.truth.world.segment()
        hand = labels == 2
        assert hand.sum() > 500
        # every hand pixel is found by the perception's HSV range, nothing else is
        assert (mask[hand] > 0).mean() > 0.95
        assert (mask[~hand] > 0).mean() < 0.01
        w = frame.shape[1]
        cols = np.nonzero(hand)[1]
        assert (cols < w / 2).sum() > 200 and (cols > w / 2).sum() > 200
    finally:
        cell.close()


def test_depth_respects_the_d405_minimum_range():
    cell = new_cell(SPHERE, resolution="848x480")
    try:
        frame = cell.camera.read(1.0)
        valid = frame.depth[frame.depth > 0]
        assert valid.min() * DEPTH_SCALE_M >= 0.070
    finally:
        cell.close()
