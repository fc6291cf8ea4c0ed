"""Issue 6 acceptance: the first stages of a recipe (background capture, waiting for the item,
object detection) run on a hardware cell made of the emulated Dynamixel hand, the emulated MG400
and a RealSense playback of a recording made from the simulated cell."""

from __future__ import annotations

import pytest

from drivers.cell import load_cell_config, make_cell
from drivers.realsense import record_frames
from drivers.sim.cell import make_sim_cell
from drivers.testing.settings import lab_config_text
from vfgrasp_bt.app.recipe.loader import load_recipe
from vfgrasp_bt.app.runner import RunOptions, run_recipe
from vfgrasp_bt.core.types import Pose

RECIPE = """recipe: first-stages
version: 1
description: Background, item, colour model (the first stages of every product recipe).
tree:
  sequence:
    memory: true
    children:
      - capture_background: {frames: 5}
      - wait_for_object: {timeout_s: 20}
      - detect_object: {}
"""


@pytest.fixture(scope="module")
def sim_recording(tmp_path_factory) -> tuple:
    """Frames of the simulated cell: the empty scene at the grasp pose, then the sausage."""
    cell = make_sim_cell(load_cell_config("sim"), object="sausage", seed=0)
    cell.connect()
    try:
        motion = cell.arm.move_to(Pose(300.0, 0.0, 16.0), 150.0)
        while not motion.done():
            cell.camera.read(1.0)
        frames = [cell.camera.read(1.0) for _ in range(15)]
        cell.feeder.request_object()
        frames += [cell.camera.read(1.0) for _ in range(30)]
    finally:
        cell.close()
    path = tmp_path_factory.mktemp("sim") / "sim_sausage.db3"
    assert record_frames(frames, path, fps=30) == len(frames)
    return path, frames


def test_first_stages_on_the_emulated_lab_cell(dynamixel_bus, mg400_emulator, sim_recording, tmp_path):
    path, _frames = sim_recording
    config = tmp_path / "emulated.yaml"
    config.write_text(lab_config_text(dynamixel_bus, mg400_emulator, path))
    recipe_file = tmp_path / "first_stages.yaml"
    recipe_file.write_text(RECIPE)
    cell = make_cell(load_cell_config(config))
    result = run_recipe(load_recipe(recipe_file), cell, RunOptions(run_dir=tmp_path / "run", quiet=True,
                                                                   handle_signals=False))
    assert result.outcome == "success", result.reason
    events = {e["kind"]: e for e in result.summary["decisions"]}
    assert "background_captured" in events or any(
        s["tag"] == "capture_background" and s["status"] == "success" for s in result.summary["stages"])
    present = events["object_present"]
    # the sausage appeared after the 15 empty frames (one may be lost at the start of a playback)
    assert present["values"]["area_px"] > 1000
    detected = events["object_detected"]
    assert detected["values"]["area_px"] == pytest.approx(present["values"]["area_px"], rel=0.2)
    assert result.summary["cell"] == "emulated"
    assert result.summary["safe_state"]["applied"] is True
