"""`camera_in_hand`: the eye-in-hand mount from the cell config, pixels + depth -> hand-frame mm."""

from __future__ import annotations

import numpy as np
import pytest

from vfgrasp_bt.core.camera_mount import CameraInHand, camera_in_hand_of, parse_camera_in_hand
from vfgrasp_bt.core.types import Intrinsics

SIM_MOUNT = CameraInHand((0.0, -95.0, 75.0), (0.0, 0.0, 0.0))
K = Intrinsics(424, 240, 213.3, 213.3, 217.05, 120.5)


def test_rotation_is_orthonormal_with_image_x_along_hand_x():
    r = SIM_MOUNT.rotation()
    assert np.allclose(r.T @ r, np.eye(3))
    assert np.allclose(r[:, 0], [1.0, 0.0, 0.0])
    forward = np.array([0.0, 95.0, -75.0]) / np.hypot(95.0, 75.0)
    assert np.allclose(r[:, 2], forward)
    assert r[2, 1] < 0 and r[1, 1] < 0, "image down points down and back towards the camera"


def test_the_principal_point_at_the_aim_distance_is_the_aim_point():
    d_m = np.hypot(95.0, 75.0) / 1000.0
    p = SIM_MOUNT.pixels_to_hand_mm(K, [[K.ppx, K.ppy]], [d_m])
    assert np.allclose(p, [[0.0, 0.0, 0.0]], atol=1e-9)


def test_a_table_point_across_the_fingers_round_trips_through_the_image():
    # a point on the table plane 20 mm across the fingers and 5 mm along the closing axis
    target = np.array([5.0, 20.0, -12.0])
    r, c = SIM_MOUNT.rotation(), np.array(SIM_MOUNT.position_mm)
    cam_m = (r.T @ (target - c)) / 1000.0
    u, v = K.project(*cam_m)
    back = SIM_MOUNT.pixels_to_hand_mm(K, [[u, v]], [cam_m[2]])
    assert np.allclose(back[0], target, atol=1e-9)
    assert v < K.ppy, "farther across the fingers is higher in the image"


def test_parse_and_read_from_a_config():
    mount, why = parse_camera_in_hand({"position_mm": [0, -95, 75], "look_at_mm": [0, 0, 0]})
    assert why is None and mount == SIM_MOUNT
    assert camera_in_hand_of({"camera_in_hand": SIM_MOUNT.as_config()}) == SIM_MOUNT
    assert camera_in_hand_of({}) is None


@pytest.mark.parametrize("value, message", [
    ([0, 1, 2], "must be a mapping"),
    ({"position_mm": [0, -95]}, "position_mm and look_at_mm must be [x, y, z] in mm"),
    ({"position_mm": [0, -95, 75], "aim": [0, 0, 0]}, "unknown key(s) aim"),
    ({"position_mm": [-50, 0, 0], "look_at_mm": [0, 0, 0]}, "not along the hand's x axis"),
])
def test_bad_mounts_say_why(value, message):
    mount, why = parse_camera_in_hand(value)
    assert mount is None and message in why


@pytest.mark.sim
def test_the_sim_builds_its_camera_where_the_cell_config_says():
    from drivers.cell import load_cell_config
    from drivers.sim.cell import make_sim_cell

    config = load_cell_config("sim")
    config["camera_in_hand"] = {"position_mm": [0.0, -90.0, 80.0], "look_at_mm": [0.0, 5.0, 0.0]}
    cell = make_sim_cell(config)
    try:
        mount = camera_in_hand_of(cell.config)
        assert mount == CameraInHand((0.0, -90.0, 80.0), (0.0, 5.0, 0.0))
        world = cell.truth.world  # type: ignore[union-attr]
        pos_m, rot = world.camera_pose()
        tcp_mm = world.arm.pose[:3]  # r = 0 at home: hand axes = world axes
        assert np.allclose(pos_m * 1000.0 - tcp_mm, mount.position_mm, atol=1e-6)
        assert np.allclose(rot, mount.rotation(), atol=1e-6)
    finally:
        cell.close()


def test_a_bad_mount_in_the_sim_cell_config_names_its_line(tmp_path):
    from drivers.cell import load_cell_config
    from drivers.sim.cell import make_sim_cell
    from vfgrasp_bt.core.errors import CellConfigError

    path = tmp_path / "cell.yaml"
    path.write_text("kind: sim\ncamera_in_hand: {position_mm: [0, -95]}\n")
    with pytest.raises(CellConfigError) as e:
        make_sim_cell(load_cell_config(path))
    assert f"{path}:2:" in str(e.value) and "position_mm and look_at_mm must be [x, y, z] in mm" in str(e.value)
