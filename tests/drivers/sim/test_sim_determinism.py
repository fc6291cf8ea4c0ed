"""Same seed -> identical frames and ground truth; another seed -> another placement in range."""

from __future__ import annotations

import hashlib

from tests.drivers.sim.conftest import close_until_stall, new_cell, run_frames


def _episode(seed: int) -> tuple[list[str], dict]:
    cell = new_cell("strawberry", seed=seed)
    try:
        cell.feeder.request_object()
        hashes = []
        for _ in range(5):
            f = cell.camera.read(1.0)
            hashes.append(hashlib.sha256(f.color_bgr.tobytes() + f.depth.tobytes()).hexdigest())
        close_until_stall(cell, 300.0, max_frames=10)
        run_frames(cell, 3)
        f = cell.camera.read(1.0)
        hashes.append(hashlib.sha256(f.color_bgr.tobytes() + f.depth.tobytes()).hexdigest())
        return hashes, cell.truth.ground_truth()
    finally:
        cell.close()


def test_same_seed_same_frames_and_truth_other_seed_other_placement():
    a_frames, a_truth = _episode(7)
    b_frames, b_truth = _episode(7)
    assert a_frames == b_frames
    assert a_truth == b_truth
    c_frames, c_truth = _episode(8)
    assert c_truth["placement"] != a_truth["placement"]
    assert c_frames[0] != a_frames[0]
    from drivers.sim.catalogue import load_object

    p = load_object("strawberry").placement
    for truth in (a_truth, c_truth):
        pl = truth["placement"]
        assert p.x_mm[0] <= pl["dx_mm"] <= p.x_mm[1]
        assert p.y_mm[0] <= pl["dy_mm"] <= p.y_mm[1]
        assert p.yaw_deg[0] <= pl["dyaw_deg"] <= p.yaw_deg[1]


def test_scene_starts_empty_and_the_item_appears_on_request():
    cell = new_cell("toy_cake")
    try:
        world = cell.truth.world
        empty = world.segment()
        assert not (empty == 3).any()
        assert cell.truth.ground_truth()["object_present"] is False
        cell.feeder.request_object()
        run_frames(cell, 2)
        assert (world.segment() == 3).sum() > 500
        truth = cell.truth.ground_truth()
        here = cell.arm.pose()
        assert abs(truth["object_pose"]["x_mm"] - here.x_mm) <= 4.5
        cell.feeder.remove_object()
        run_frames(cell, 1)
        assert not (world.segment() == 3).any()
    finally:
        cell.close()
