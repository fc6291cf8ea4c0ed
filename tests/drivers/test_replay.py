"""The replay cell plays a recorded run back frame for frame, with the recorded driver states."""

from __future__ import annotations

import numpy as np
import py_trees
import pytest

from behaviours.move import Move
from behaviours.release import Release
from behaviours.sense import Sense
from drivers import make_cell
from drivers.mock import cell_from_rig, make_rig
from drivers.mock_scene import attach_synthetic_scene
from drivers.replay import load_ticks
from vfgrasp_bt.app.runner import Runner, RunOptions
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import CellConfigError, DeviceTimeout
from vfgrasp_bt.core.limits import Limits


@pytest.fixture
def recorded(tmp_path):
    rig = make_rig()
    attach_synthetic_scene(rig)
    rig.feeder.request_object()
    frames = []
    tree = py_trees.composites.Sequence("tree", memory=True, children=[
        Move(name="tree/move", to={"x_mm": 250, "y_mm": 0, "z_mm": 110}, speed_mm_s=50), Release(name="tree/release")])
    runner = Runner(tree, cell_from_rig(rig), limits=Limits(), info={"recipe": "t"}, implicit=[Sense(name="sense")],
                    options=RunOptions(run_dir=tmp_path / "run", quiet=True))
    orig_read = rig.camera.read

    def read(timeout_s):
        f = orig_read(timeout_s)
        frames.append(f)
        return f

    rig.camera.read = read
    result = runner.run()
    assert result.ok
    return tmp_path / "run", frames, rig


def test_ticks_match_the_recording(recorded):
    run_dir, frames, _ = recorded
    ticks = load_ticks(run_dir / "log.mcap")
    assert len(ticks) == len(frames)
    for tick, frame in zip(ticks, frames, strict=True):
        assert tick.frame.index == frame.index
        assert tick.time_s == pytest.approx(frame.timestamp_s)
        assert np.array_equal(tick.frame.color_bgr, frame.color_bgr), "PNG frames are lossless"
        assert np.array_equal(tick.frame.depth, frame.depth)
        assert tick.frame.intrinsics.fx == pytest.approx(frame.intrinsics.fx)
        assert tick.hand is not None and tick.arm is not None


def test_replay_cell_reports_recorded_states(recorded):
    run_dir, frames, _rig = recorded
    cell = make_cell({"kind": "replay", "run": str(run_dir), "_path": "test"})
    sense = Sense(name="sense")
    sense.setup(cell=cell)
    cell.connect()
    poses = []
    for _ in frames:
        sense.tick_once()
        poses.append(py_trees.blackboard.Blackboard.get(K.ARM_STATE).pose.z_mm)
    assert poses[0] == pytest.approx(120.0, abs=2.0) and poses[-1] == pytest.approx(110.0)
    assert cell.clock.now() == pytest.approx(frames[-1].timestamp_s)
    with pytest.raises(DeviceTimeout, match="the recording has ended"):
        cell.camera.read(1.0)
    cell.hand.command({"left": 0.5, "right": 0.5})
    cell.hand.flush()
    assert cell.truth.ground_truth()["hand_commands"] == 1


def test_missing_run_folder_is_a_clear_error(tmp_path):
    with pytest.raises(CellConfigError, match="no run log at"):
        make_cell({"kind": "replay", "run": str(tmp_path / "nope"), "_path": "cell.yaml"})


def test_the_replay_cell_takes_the_recorded_cells_camera_mount(tmp_path):
    import json

    from drivers.replay import _recorded_camera_mount

    assert _recorded_camera_mount(tmp_path) is None, "no summary"
    mount = {"position_mm": [0.0, -95.0, 75.0], "look_at_mm": [0.0, 0.0, 0.0]}
    (tmp_path / "summary.json").write_text(json.dumps({"camera_in_hand": mount}))
    assert _recorded_camera_mount(tmp_path) == mount
    (tmp_path / "summary.json").write_text(json.dumps({"camera_in_hand": {"position_mm": [1, 2]}}))
    assert _recorded_camera_mount(tmp_path) is None, "a malformed mount is not used"
