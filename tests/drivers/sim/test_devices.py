"""The sim devices' own rules: errors named by device, arm targets checked against its reach,
the camera's D405 depth units and minimum range."""

from __future__ import annotations

import numpy as np
import pytest

from drivers.cell import load_cell_config
from drivers.sim.cell import make_sim_cell
from vfgrasp_bt.core.errors import DeviceError
from vfgrasp_bt.core.types import Pose


@pytest.fixture(scope="module")
def cell():
    c = make_sim_cell(load_cell_config("sim"), object="toy_cake", seed=0)
    yield c
    c.close()


def test_camera_must_be_started(cell):
    cell.camera.stop()
    with pytest.raises(DeviceError, match="read\\(\\) before start\\(\\)"):
        cell.camera.read(1.0)
    cell.camera.start()
    f = cell.camera.read(1.0)
    assert f.depth.dtype == np.uint16 and f.depth_scale_m == 1e-4
    valid = f.depth[f.depth > 0] * f.depth_scale_m
    assert valid.min() >= 0.04, "nothing closer than the D405's minimum range at 424x240"


def test_hand_rejects_unknown_fingers_and_bad_limits(cell):
    with pytest.raises(DeviceError, match="unknown finger 'middle'"):
        cell.hand.command({"middle": 0.5})
    with pytest.raises(DeviceError, match="must be positive"):
        cell.hand.set_current_limit_ma(0.0)


def test_arm_targets_outside_the_reach_are_refused_not_clamped(cell):
    m = cell.arm.move_to(Pose(10.0, 0.0, 50.0), 100.0)
    assert m.done() and "out of reach" in m.error
    m = cell.arm.move_to(Pose(300.0, 0.0, 400.0), 100.0)
    assert m.done() and "outside" in m.error
    m = cell.arm.move_to(Pose(300.0, 0.0, 100.0), -1.0)
    assert "must be positive" in m.error


def test_the_hand_current_cap_holds_from_the_first_frame():
    c = make_sim_cell(load_cell_config("sim"), object="toy_cake", seed=0)
    try:
        world = c.truth.world
        assert world.current_limit_ma == world.servo.default_limit_ma == 500.0
        c.hand.cap_current_ma(900.0)
        assert world.current_limit_ma == 500.0, "a cap above the servo's own current keeps its own"
        c.hand.set_current_limit_ma(800.0)
        c.hand.cap_current_ma(300.0)  # lowers a pending limit too
        assert world.current_limit_ma == 300.0, "at once, not at the next flush"
        c.hand.flush()
        assert world.current_limit_ma == 300.0
        c.hand.set_current_limit_ma(1000.0)
        c.hand.flush()
        assert world.current_limit_ma == 300.0, "a later limit is capped"
        c.hand.set_current_limit_ma(120.0)
        c.hand.flush()
        assert world.current_limit_ma == 120.0
        with pytest.raises(DeviceError, match=r"current cap 0\.0 mA must be positive"):
            c.hand.cap_current_ma(0.0)
    finally:
        c.close()
