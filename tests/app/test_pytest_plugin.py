"""The pytest plugin's fixtures and `tick_until`, used here the way a user's tests use them (the
plugin is loaded through its entry point, as in any project that installs vfgrasp-bt)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import py_trees
import pytest
from py_trees.common import Status

from drivers.mock import MockCamera
from tests.app.close_to_stage import CloseTo
from vfgrasp_bt.app.pytest_plugin import frame, tick_until
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import DeviceFault, DeviceTimeout


def test_the_blackboard_is_clear_at_the_start_of_each_test_first():
    py_trees.blackboard.Blackboard.set("/plugin/left_over", 1)


def test_the_blackboard_is_clear_at_the_start_of_each_test_second():
    assert "/plugin/left_over" not in py_trees.blackboard.Blackboard.keys()
    py_trees.blackboard.Blackboard.set("/plugin/left_over", 1)


def test_tick_until_runs_a_stage_on_the_mock_cell(mock_cell):
    stage = CloseTo(closure=0.4)
    ticks = tick_until(stage, mock_cell)
    assert stage.status == Status.SUCCESS and 5 < ticks < 30
    assert mock_cell.hand.commands[0][1] == {"left": 0.4, "right": 0.4}
    assert mock_cell.clock.now() == pytest.approx(ticks / 30.0)  # one frame period per tick
    assert py_trees.blackboard.Blackboard.get(K.CAMERA_FRAME).index == ticks - 1  # sense ran first


def test_tick_until_takes_a_predicate_and_continues_the_same_tree(mock_cell):
    stage = CloseTo(closure=0.8)
    assert tick_until(stage, mock_cell, lambda s: s.status == Status.RUNNING) == 1
    assert tick_until(stage, mock_cell, max_ticks=60) > 1
    assert stage.status == Status.SUCCESS and {tuple(c.values()) for _, c in mock_cell.hand.commands} == {(0.8, 0.8)}


def test_tick_until_fails_the_test_naming_what_runs(mock_cell):
    mock_cell.hand.block_at = {"left": 0.2, "right": 0.2}  # an item in the way
    stage = CloseTo(closure=0.6)
    with pytest.raises(AssertionError, match=r"^close_to: predicate not met within 10 ticks \(status RUNNING; "
                                             r"running: close_to \(no message\)\)$"):
        tick_until(stage, mock_cell, max_ticks=10)


def test_scripted_frames_reach_the_blackboard(scripted_cell):
    red = np.zeros((48, 64, 3), np.uint8)
    red[..., 2] = 255
    cell = scripted_cell(lambda i, t: frame(red, depth_mm=300.0 + i, index=i, t_s=t), width=64, height=48)
    tick_until(CloseTo(), cell, lambda _: py_trees.blackboard.Blackboard.get(K.CAMERA_FRAME).index == 3)
    got = py_trees.blackboard.Blackboard.get(K.CAMERA_FRAME)
    assert got.color_bgr.shape == (48, 64, 3) and got.color_bgr[0, 0].tolist() == [0, 0, 255]
    assert got.depth_m()[0, 0] == pytest.approx(0.303)


def test_scripted_faults_fire_at_their_time(scripted_cell):
    cell = scripted_cell(hand_fault=(0.2, "overload on left"))
    with pytest.raises(DeviceFault, match="hand: overload on left"):
        tick_until(CloseTo(closure=0.9), cell)
    assert cell.clock.now() == pytest.approx(0.2, abs=1 / 30)
    arm = scripted_cell(arm_fault=(0.0, "collision detected"))
    with pytest.raises(DeviceFault, match="arm: collision detected"):
        tick_until(CloseTo(), arm)
    late = scripted_cell(camera_timeout_at_s=0.1)
    with pytest.raises(DeviceTimeout, match="camera: no frame within"):
        tick_until(CloseTo(closure=0.9), late)


def test_scripted_frames_from_a_list_run_out_as_a_camera_timeout(scripted_cell):
    grey = np.full((48, 64, 3), 90, np.uint8)
    cell = scripted_cell([frame(grey, index=i) for i in range(3)], width=64, height=48)
    with pytest.raises(DeviceTimeout, match="the frame source is exhausted"):
        tick_until(CloseTo(closure=0.9), cell)
    assert isinstance(cell.camera, MockCamera) and cell.camera.reads == 3


def test_frame_takes_a_depth_image_or_one_value():
    img = np.zeros((2, 3, 3), np.uint8)
    depth = np.array([[100.0, 200.0, 300.0], [400.0, 500.0, 600.0]])
    f = frame(img, depth)
    assert np.allclose(f.depth_m(), depth / 1000.0)
    assert np.allclose(frame(img).depth_m(), 0.25)
    assert f.intrinsics.width == 3 and f.intrinsics.height == 2


@pytest.mark.sim
def test_the_simulated_cell_by_object_and_seed(sim_cell):
    a, b = sim_cell(object="tofu", seed=3), sim_cell(object="tofu", seed=3)
    assert a.truth.world.spec.name == "tofu"
    assert tick_until(CloseTo(closure=0.3), a, lambda _: a.clock.now() > 0.49) == 15
    assert tick_until(CloseTo(closure=0.3), b, lambda _: b.clock.now() > 0.49) == 15
    left = a.hand.state().fingers["left"].closure
    assert left > 0.1 and left == b.hand.state().fingers["left"].closure  # bit-deterministic
    assert sim_cell(resolution="640x480").camera.intrinsics.width == 640


def test_the_emulated_lab_cell(lab_cell, dynamixel_bus, mg400_emulator):
    assert lab_cell.name == "emulated"
    assert lab_cell.hand.state().fingers["left"].error is None
    assert "EnableRobot()" in mg400_emulator.log and set(dynamixel_bus.servos) == {1, 2}


def test_the_example_in_the_docs_passes(tmp_path):
    """docs/testing.md §2's example, run by pytest as a user's test file outside this repository."""
    text = (Path(__file__).resolve().parents[2] / "docs" / "testing.md").read_text(encoding="utf-8")
    section = text[text.index("## §2 "):text.index("## §3 ")]
    (code,) = re.findall(r"```python\n(.*?)```", section, re.S)
    (tmp_path / "test_close_to.py").write_text(code)
    res = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_close_to.py"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "2 passed" in res.stdout
