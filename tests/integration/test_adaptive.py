"""Method B on the simulated cell (lean: one rigid item, a few seconds of cell time).

What is checked here: the current -> force calibration on the sim cell, and that the estimator
built from it reads the pad sensors' force within its stated uncertainty. The full acceptance
(ranking, 10-seed success table) is `vfgrasp bench adaptive`, not the test suite.
"""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")

from drivers.cell import load_cell_config
from drivers.force import CurrentForceEstimator
from drivers.sim.cell import make_sim_cell
from vfgrasp_bt.app.commands.calibrate import calibrate_force

pytestmark = pytest.mark.sim


def test_current_calibration_on_the_sim_cell_matches_the_pads():
    cell = make_sim_cell(load_cell_config("sim"), object="toy_cake", seed=0)
    try:
        cal, samples = calibrate_force(cell, cell.force.read, steps=6, step=0.004, settle_s=0.2)
        for c in cal.values():
            assert c.gain_n_per_ma > 0 and c.sigma_n < 0.05
        # close again a little and compare the estimator with the pads
        est = CurrentForceEstimator(cell.hand, cal)
        cell.hand.command({"left": 0.3, "right": 0.3})
        t0 = cell.clock.now()
        while cell.clock.now() - t0 < 1.0:
            cell.camera.read(1.0)
            cell.act()
        pads, estimate = cell.force.read(), est.read()
        for f in cell.hand.fingers:
            if pads[f] > 0.3:
                assert estimate[f] == pytest.approx(pads[f], abs=3 * cal[f].uncertainty_n(pads[f]) + 0.05)
        assert len(samples) == 14
    finally:
        cell.close()


def test_adaptive_recipe_carries_a_table_coloured_tofu_seen_by_depth(tmp_path):
    """White tofu on a grey table: no colour tells it from the empty scene, so it is segmented by
    depth; contact is confirmed by the pad force (the soft block never stalls a finger)."""
    from vfgrasp_bt.app.bench.adaptive import run_one
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import trees_root

    row = run_one(load_recipe(trees_root() / "adaptive.yaml"), "tofu", 0, tmp_path / "tofu", 30.0)
    assert row["success"], row
    import json
    summary = json.loads((tmp_path / "tofu" / "summary.json").read_text())
    (detected,) = [d for d in summary["decisions"] if d["kind"] == "object_detected"]
    assert detected["values"]["colours"].startswith("depth: nearer than the empty scene")
    contacts = [d["values"] for d in summary["decisions"] if d["kind"] == "contact"]
    assert {c["finger"] for c in contacts} == {"left", "right"}
    assert all(c["confirmed_by"] in ("force", "partner force") for c in contacts)


def test_adaptive_recipe_raises_a_squeeze_that_stopped_early(tmp_path):
    """Cream puff, seed 0: the probe is refused (a poor fit) and the visual squeeze stops at its first
    frame (IfG3) with ~0.4 N; the servo raises the grip towards the carry force, never past what the
    refused probe pressed the puff with (its larger pad reading), and the puff is carried undamaged.
    (The egg, seed 3, took this path until the approach stage shifted the timing by a frame; its
    probe now fits.)"""
    import json

    from vfgrasp_bt.app.bench.adaptive import run_one
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import trees_root

    row = run_one(load_recipe(trees_root() / "adaptive.yaml"), "cream_puff", 0, tmp_path / "puff", 30.0)
    assert row["success"], row
    summary = json.loads((tmp_path / "puff" / "summary.json").read_text())
    (refused,) = [d for d in summary["decisions"] if d["kind"] == "stiffness_refused"]
    peak = refused["values"]["peak_pad_n"]  # the servo acts on the larger pad reading
    assert peak >= max(row[1] for row in refused["values"]["curve"])
    targets = [d for d in summary["decisions"] if d["kind"] == "force_target"]
    assert "raised to" in targets[0]["message"], targets[0]
    assert targets[0]["values"]["target_n"] <= peak + 1e-3
    assert targets[0]["values"]["target_n"] > targets[0]["values"]["present_n"]


@pytest.mark.xfail(strict=True, reason=(
    "a known failure of the general recipe on the chip: held at the capped 0.6 N (below the 1.37 N that "
    "carries it) the chip is pushed 40 mm up into the hand at the set-down and the place reports it lost; "
    "the chip's own recipe (trees/potato_chip.yaml) carries it"))
def test_adaptive_recipe_carries_a_potato_chip_met_low_and_held_below_where_it_moved(tmp_path):
    """Potato chip, seed 0: `approach` finds it low and flat and meets it under its equator with
    pre-shaped fingers; the rigid chip rides up between the pads as they close, so the travel fit is
    refused, the image shows the pads did not close at the contact (hard), and the hold stays under
    the force at which the fingers began to travel past the contact. At the generic height (before
    the approach stage) it was wedged out and dropped on every seed."""
    import json

    from vfgrasp_bt.app.bench.adaptive import run_one
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import trees_root

    row = run_one(load_recipe(trees_root() / "adaptive.yaml"), "potato_chip", 0, tmp_path / "chip", 30.0)
    assert row["success"], row
    decisions = json.loads((tmp_path / "chip" / "summary.json").read_text())["decisions"]
    (approach,) = [d for d in decisions if d["kind"] == "approach"]
    assert approach["values"]["low"] is True and approach["values"]["dz_mm"] == -4.0
    assert [d for d in decisions if d["kind"] == "stiffness_image_check"]
    (stiffness,) = [d for d in decisions if d["kind"] == "stiffness"]
    assert stiffness["values"]["klass"] == "hard" and 0.3 < stiffness["values"]["yield_force_n"] < 1.5
    target = next(d for d in decisions if d["kind"] == "force_target")
    assert target["values"]["target_n"] <= 0.8 * stiffness["values"]["yield_force_n"] + 1e-3
    assert row["peak_pad_force_n"] and max(row["peak_pad_force_n"].values()) < 3.0, "the chip breaks at 3 N"


@pytest.mark.parametrize("seed", [1, 2])
def test_adaptive_recipe_never_holds_a_cream_puff_past_what_it_was_seen_to_take(tmp_path, seed):
    """Cream puff, other placements: whichever way the hold is chosen (a fitted probe, a refused one,
    the visual squeeze), the puff is carried undamaged and no hold target exceeds the largest pad force
    the stiffness probe pressed it with. Which path each case takes is tested on the
    planner (tests/core/test_hold.py) and the stage (tests/behaviours/test_force_hold.py)."""
    import json

    from vfgrasp_bt.app.bench.adaptive import run_one
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import trees_root

    row = run_one(load_recipe(trees_root() / "adaptive.yaml"), "cream_puff", seed, tmp_path / "puff", 30.0)
    assert row["success"] and not row["damaged"], row
    decisions = json.loads((tmp_path / "puff" / "summary.json").read_text())["decisions"]
    probes = [d["values"] for d in decisions if d["kind"] in ("stiffness", "stiffness_refused")]
    assert probes, "the probe ran and said what it measured"
    pressed = max(float(p.get("peak_pad_n") or 0.0) for p in probes)
    targets = [d["values"]["target_n"] for d in decisions if d["kind"] == "force_target"]
    assert targets and max(targets) <= pressed + 1e-3, (targets, pressed)


def test_adaptive_recipe_lets_the_place_set_a_low_approached_chip_down(tmp_path):
    """Potato chip, seed 1: approached low, the place ends by opening the fingers slowly onto the table.
    The force servo runs beside the place; it lets the hand go once the set-down starts, so the fingers
    open and the chip is placed (holding its closure, it kept them shut until the run timed out)."""
    import json

    from vfgrasp_bt.app.bench.adaptive import run_one
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import trees_root

    row = run_one(load_recipe(trees_root() / "adaptive.yaml"), "potato_chip", 1, tmp_path / "chip", 30.0)
    assert row["success"] and not row["damaged"], row
    decisions = json.loads((tmp_path / "chip" / "summary.json").read_text())["decisions"]
    (approach,) = [d for d in decisions if d["kind"] == "approach"]
    assert approach["values"]["low"] is True
    (placed,) = [d for d in decisions if d["kind"] == "placed"]
    assert "fingers opened to" in placed["message"]
