"""The recipe's current limit holds from connect to close: on the simulated cell the hand's current
limit is read at every frame of a whole run of a recipe with a low limit; on the emulated lab cell
every write of the servos' Current Limit, Goal Current and Torque Enable registers is replayed."""

from __future__ import annotations

from drivers.cell import load_cell_config, make_cell
from drivers.sim.cell import make_sim_cell
from drivers.testing.settings import lab_config_text
from vfgrasp_bt.app.recipe.loader import load_recipe
from vfgrasp_bt.app.recipe.paths import trees_root
from vfgrasp_bt.app.runner import RunOptions, run_recipe


def test_a_whole_sim_run_never_holds_more_than_the_recipe_limit(tmp_path):
    recipe = load_recipe(trees_root() / "potato_chip.yaml")
    limit = recipe.limits.max_current_ma
    cell = make_sim_cell(load_cell_config("sim"), object=recipe.object["sim"], seed=0)
    world = cell.truth.world
    assert limit < world.servo.default_limit_ma, "the servo's own current is above the recipe's limit"
    held: list[float] = []  # the current limit the world applies over each frame
    read = cell.camera.read

    def reading(timeout_s: float):
        if world.torque_on:
            held.append(world.current_limit_ma)
        return read(timeout_s)

    cell.camera.read = reading  # type: ignore[method-assign]
    result = run_recipe(recipe, cell, RunOptions(run_dir=tmp_path / "run", quiet=True, handle_signals=False,
                                                 frames_every=0))
    assert result.outcome == "success", result.reason
    assert len(held) > 100 and max(held) == limit, "every frame from the first at the recipe's limit, not above"
    assert world.current_limit_ma <= min(limit, cell.safe_state.current_ma), "and the safe state after it"


def test_a_whole_emulated_lab_run_never_holds_more_than_the_recipe_limit(dynamixel_bus, mg400_emulator,
                                                                       realsense_recording, tmp_path):
    config = tmp_path / "emulated.yaml"
    config.write_text(lab_config_text(dynamixel_bus, mg400_emulator, realsense_recording))
    recipe_file = tmp_path / "low.yaml"
    recipe_file.write_text("recipe: low-current\nversion: 1\nlimits: {max_current_ma: 100}\n"
                           "tree: {wait: {duration_s: 60}}\n")
    recipe = load_recipe(recipe_file)
    cell = make_cell(load_cell_config(config))
    assert cell.safe_state.current_ma > 100, "the cell's safe current is above this recipe's limit"
    result = run_recipe(recipe, cell, RunOptions(run_dir=tmp_path / "run", quiet=True, handle_signals=False))
    # the run lasts until the recording ends: connect, every cycle, the fault, the safe state, close
    assert result.outcome == "device_error" and "the recording ended" in result.reason, result.reason
    assert result.summary["safe_state"] == {"applied": True, "problems": [], "hand": "hold", "current_ma": 100}
    cap = int(100 // 2.69)
    for s in dynamixel_bus.servos.values():
        assert dynamixel_bus.wait_until(lambda s=s: s.goal_current == cap)  # the safe state's write has landed
        held = s.held_currents()
        assert held and max(held) <= cap, f"servo {s.servo_id} held {max(held)} LSB above {cap}"
        assert s.get(38, 2) == cap, "the Current Limit register itself is the recipe's limit"
