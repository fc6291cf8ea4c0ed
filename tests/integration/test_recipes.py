"""Acceptance on the simulated cell: the six paper recipes, the IfG stop, regrasp, the drop guard,
and no false success: a run never reports success when ground truth says dropped, not placed or
damaged.

Each run is a full pick-and-place at 424x240 / 30 fps with no frame log (5-10 s of wall time
each). The runs are independent, so one module fixture runs them all in a pool of two processes
(this machine's cores) and the tests read the summaries. Outcomes are judged by the sim's ground
truth, which the behaviours never see.
"""

from __future__ import annotations

import multiprocessing
import os
import shutil
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

pytestmark = [pytest.mark.sim, pytest.mark.slow]

TREES = Path(__file__).resolve().parents[2] / "trees"
OBJECTS = ("toy_cake", "toy_cupcake", "sausage", "potato_chip", "cream_puff", "hamburger_steak")
NO_IFG_STOP = "  squeeze_thresholds: {ifg1: 0, ifg2: 1.0e6, ifg3: 1.0e6, ifg4: 1.0e6}\n"
NO_STRAIN_LIMIT = "  squeeze_max_strain: 0\n"
NO_GUARD = "  drop_px: 0\n  place_drop_px: 0\n"   # the lift's and the place's drop guards off
# The off-centre chip: placed 18 mm across the fingers (the pads' 20 mm width meets it near one end
# of its 55 mm length, off the pads' centre line), seed 2: the first finger to touch it pivots it
# (ground truth: -12 to +20 deg in 3 frames) while the fingers close, before contact is confirmed;
# close_until_contact's turn watch (the chip's tracked texture in the hand frame) sees it pass 8 deg.
# A chip left on the table by the lift (the fingers slide up over it) is seen in depth (its top never
# rose), so the regrasp retries it. The turn the paper saw "during the squeeze" happens when the
# fingers first press the chip, and both stages watch it with the same tracked measure. How many
# off-centre placements are carried: vfgrasp_bt/app/bench/RESULTS.md.
# The slippery hamburger steak on an aggressive path: a weaker grip (IfG1 0.01 ends the squeeze at
# ~3 N a pad; 2 * 0.2 * 3 N = 1.2 N of friction for its 1.08 N weight, and the sim's pads slip below
# that), a slow first 15 mm (5 mm/s: a slip at lift-off then slides at the lift speed, ~0.3 px per
# frame, while the patty still rests on the table, so the 3 px drop guard sees it within ~10 frames),
# one 0.1 closure tightening (back to the default grip's ~0.26 closure, which holds 2 g sideways)
# with a 2-frame settle, then 4 sideways strokes at 20000 mm/s^2 (2 g: sqrt(1 + 2^2) * 1.08 N =
# 2.4 N asks ~6 N a pad). Without the guard the fingers slide up off the patty at lift-off.
AGGRESSIVE_HAMBURGER = ("  squeeze_thresholds: {ifg1: 0.01, ifg2: 8.0, ifg3: 0.6, ifg4: 0.15}\n"
                        "  lift_off_mm: 15\n  lift_off_speed_mm_s: 5\n  guard_settle_frames: 2\n"
                        "  tighten_step: 0.1\n  shake_accel_mm_s2: 20000\n  shake_cycles: 4\n")
OFF_CENTRE_CHIP = {"seed": 2, "cell": {"placement_offset_mm": [0.0, 18.0]}}
LEFT_BEHIND_CHIP = {"seed": 2, "cell": {"placement_offset_mm": [0.0, 24.0]}}


def run(recipe_path: str, run_dir: str, seed: int = 0, cell_overrides: dict | None = None) -> dict:
    from drivers import make_cell
    from vfgrasp_bt.app.commands.run import cell_config_for
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.runner import RunOptions, run_recipe

    recipe = load_recipe(Path(recipe_path))
    config = cell_config_for("sim", recipe, None, seed)
    config.update(cell_overrides or {})
    cell = make_cell(config)
    result = run_recipe(recipe, cell, RunOptions(run_dir=Path(run_dir), quiet=True, frames_every=0,
                                                 handle_signals=False, timeout_s=60.0))
    return result.summary


def variant(root: Path, base: str, name: str, params: str) -> Path:
    """A recipe extending a built-in one with other params, in the copy of trees/ at `root`."""
    path = root / f"{name}.yaml"
    path.write_text(f"recipe: {name}\nversion: 1\nextends: {base}.yaml\nparams:\n{params}")
    return path


@pytest.fixture(scope="module")
def summaries(tmp_path_factory) -> dict[str, dict]:
    tmp = tmp_path_factory.mktemp("recipes")
    root = tmp / "trees"
    shutil.copytree(TREES, root)
    runs = {name: root / f"{name}.yaml" for name in OBJECTS}
    runs["cream_puff_no_ifg"] = variant(root, "cream_puff", "cream_puff_no_ifg", NO_IFG_STOP + NO_STRAIN_LIMIT)
    runs["cream_puff_strain_only"] = variant(root, "cream_puff", "cream_puff_strain_only", NO_IFG_STOP)
    runs["hamburger_aggressive"] = variant(root, "hamburger_steak", "hamburger_aggressive", AGGRESSIVE_HAMBURGER)
    runs["hamburger_aggressive_no_guard"] = variant(root, "hamburger_steak", "hamburger_aggressive_no_guard",
                                                    AGGRESSIVE_HAMBURGER + NO_GUARD)
    os.environ.setdefault("MUJOCO_GL", "egl")
    # spawn, not fork: a forked child inherits the parent's threads' locks (run-record writers,
    # emulator threads, EGL) and can hang forever
    with ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {k: pool.submit(run, str(p), str(tmp / k)) for k, p in runs.items()}
        futures["potato_chip_off_centre"] = pool.submit(
            run, str(runs["potato_chip"]), str(tmp / "potato_chip_off_centre"), OFF_CENTRE_CHIP["seed"],
            OFF_CENTRE_CHIP["cell"])
        futures["potato_chip_left_behind"] = pool.submit(
            run, str(runs["potato_chip"]), str(tmp / "potato_chip_left_behind"), LEFT_BEHIND_CHIP["seed"],
            LEFT_BEHIND_CHIP["cell"])
        return {k: f.result() for k, f in futures.items()}


@pytest.mark.parametrize("name", OBJECTS)
def test_the_guard_settings_reach_the_place(name, tmp_path):
    # no sim run: the transport subtree passes the place's guard settings through, so a 'guard
    # off' variant turns off the place's drop guard too, and a recipe keeps the place's defaults
    from vfgrasp_bt.app.recipe.loader import load_recipe

    def place(recipe_path: Path) -> dict:
        nodes = [n for n in load_recipe(recipe_path).nodes() if n.tag == "place"]
        assert len(nodes) == 1
        return nodes[0].params

    root = tmp_path / "trees"
    shutil.copytree(TREES, root)
    default = place(root / f"{name}.yaml")
    assert (default["drop_px"], default["on_detection"], default["tighten_step"], default["max_tightens"]) \
        == (6.0, "tighten", 0.03, 3)
    assert place(variant(root, name, f"{name}_no_guard", NO_GUARD))["drop_px"] == 0
    tuned = "  place_on_detection: fail\n  place_tighten_step: 0.05\n  place_max_tightens: 1\n"
    p = place(variant(root, name, f"{name}_tuned", tuned))
    assert (p["on_detection"], p["tighten_step"], p["max_tightens"]) == ("fail", 0.05, 1)


def kinds(summary: dict, kind: str) -> list[dict]:
    return [e for e in summary["decisions"] if e["kind"] == kind]


def carried(summary: dict) -> bool:
    t = summary["ground_truth"]
    return (summary["outcome"] == "success" and t["lifted"] and t["placed"] and not t["dropped"]
            and not t["damaged"])


@pytest.mark.parametrize("name", OBJECTS)
def test_recipe_picks_and_places_its_object(name, summaries):
    s = summaries[name]
    assert kinds(s, "grasp_complete"), "an IfG index ended the squeeze"
    assert kinds(s, "lifted"), "the disturbing path was followed to its end"
    assert carried(s), (s["outcome"], s["failure_reason"], s["ground_truth"])


def test_no_run_reports_success_against_ground_truth(summaries):
    # success is "grasped and not dropped": a drop after the lift fails the run (regrasp refuses to
    # recover it unless recover_drops), and a fall in the place's unguarded final descent fails it
    for name, s in summaries.items():
        t = s["ground_truth"]
        if s["outcome"] == "success":
            assert t["lifted"] and t["placed"] and not t["dropped"] and not t["damaged"], (name, t)


def test_without_the_ifg_stop_a_soft_object_is_damaged(summaries):
    # same cream puff recipe, thresholds out of reach and no strain limit: the squeeze only ends at
    # its travel limit
    s = summaries["cream_puff_no_ifg"]
    assert not kinds(s, "grasp_complete")
    assert s["ground_truth"]["damaged"], s["ground_truth"]
    assert not summaries["cream_puff"]["ground_truth"]["damaged"]


def test_without_the_ifg_stop_the_strain_limit_holds_the_cream_puff_undamaged(summaries):
    # the recipe's squeeze_max_strain alone: the squeeze holds where the pads' gap closed by 0.15
    s = summaries["cream_puff_strain_only"]
    (done,) = kinds(s, "grasp_complete")
    assert done["values"]["index"] == "strain" and done["values"]["value"] >= 0.15, done
    assert not s["ground_truth"]["damaged"], s["ground_truth"]


def after(summary: dict, event: dict) -> list[dict]:
    return summary["decisions"][summary["decisions"].index(event) + 1:]


def test_an_off_centre_potato_chip_that_turns_as_the_fingers_close_is_regrasped_re_centred(summaries):
    s = summaries["potato_chip_off_centre"]
    turns = [e for e in kinds(s, "rotation_detected") if e["stage"].endswith("/close_until_contact")]
    assert turns, "the chip turned while the fingers closed on it"
    turn = turns[0]
    assert abs(turn["values"]["angle_deg"]) > turn["values"]["threshold_deg"]
    regrasps = [e for e in after(s, turn) if e["kind"] == "regrasp"]
    assert regrasps, "the turn asked for a regrasp"
    regrasp = regrasps[0]
    assert "while the fingers closed on it" in regrasp["message"], regrasp["message"]
    # the approach was shifted onto the chip on both axes: what is left of the object's offset from
    # the fingers' midline after the shift is within ~2 mm (3 px at its depth), and across the
    # fingers (hand frame, from depth through the cell's camera mount) within 3 mm of the pads' centre
    assert abs(regrasp["values"]["shift_mm"]) >= 1.0 or abs(regrasp["values"]["shift_y_mm"]) >= 1.0, \
        regrasp["values"]
    assert abs(regrasp["values"]["offset_px"]) < 3.0, regrasp["values"]
    assert regrasp["values"]["across"] == "centred", regrasp["values"]
    assert abs(regrasp["values"]["offset_y_mm"]) < 3.0, regrasp["values"]
    later = after(s, regrasp)
    contacts = [e["values"]["finger"] for e in later if e["kind"] == "contact"]
    assert sorted(contacts[:2]) == ["left", "right"], contacts
    second = [e for e in later if e["kind"] in ("grasp_complete", "rotation_detected", "failure")]
    assert second and second[0]["kind"] == "grasp_complete", second[:1]


def test_the_regrasped_off_centre_potato_chip_is_then_carried(summaries):
    s = summaries["potato_chip_off_centre"]
    assert kinds(s, "regrasp")
    assert carried(s), (s["failure_reason"], s["ground_truth"])


def test_a_chip_the_lift_leaves_on_the_table_is_regrasped_and_carried(summaries):
    s = summaries["potato_chip_left_behind"]
    (left,) = kinds(s, "left_behind")
    assert left["values"]["risen_mm"] <= 3.0
    assert [e for e in after(s, left) if e["kind"] == "regrasp"], "the regrasp followed"
    assert not kinds(s, "recovered_from_drop")
    assert carried(s), (s["failure_reason"], s["ground_truth"])


def test_the_drop_guard_saves_a_slipping_hamburger_steak(summaries):
    # same recipe and seed (0), guard on vs off (drop_px 0 and place_drop_px 0)
    guarded, unguarded = summaries["hamburger_aggressive"], summaries["hamburger_aggressive_no_guard"]
    tightens = kinds(guarded, "tighten")
    assert tightens, "the drop guard tightened the grip"
    assert tightens[0]["stage"].endswith("/lift")
    assert kinds(guarded, "lifted")
    assert carried(guarded)
    assert unguarded["ground_truth"]["dropped"] or not unguarded["ground_truth"]["placed"], \
        unguarded["ground_truth"]
    assert unguarded["outcome"] != "success"
    assert not kinds(unguarded, "tighten")
    assert kinds(unguarded, "object_lost"), "without the guard the patty left the fingers"
