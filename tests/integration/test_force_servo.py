"""The force servo of trees/adaptive.yaml on the simulated cell (lean: one run, toy cupcake, seed 0).

The servo settles within 10 % of its target in under 0.5 s and holds it through the lift
disturbance; its plot is in the run folder. It is judged holding the force that carries the
cupcake's size-based mass at water's density (4.7 N per finger, `density_g_cm3: 1.0`): at the
recipe's own 0.5 g/cm^3 the target is 2.3 N, and the shake's inertial load moves the reading by up
to 21 % of that (vfgrasp_bt/app/bench/RESULTS.md §2.11). Everything is read back from what the
runner recorded (log.mcap: /force per tick, measured and target; summary.json: the
stages' times and the plots), so this also checks that a run folder carries that evidence. Whether
the pick and place worked is judged by the sim's ground truth.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

pytestmark = pytest.mark.sim

TREES = Path(__file__).resolve().parents[2] / "trees"
TOLERANCE = 0.10   # settled: every finger within 10 % of the target...
SETTLE_TICKS = 3   # ...for this many ticks in a row
LIFT_BAND = 0.10   # through the lift: every finger within 10 % of the target on every tick


def force_series(log: Path) -> list[tuple[float, dict[str, float], dict[str, float] | None]]:
    """(time s, measured N per finger, target N per finger or None) for every tick of a run."""
    from mcap.reader import make_reader

    with log.open("rb") as f:
        rows = [json.loads(msg.data) for _s, _c, msg in make_reader(f).iter_messages(topics=["/force"])]
    return [(r["cell_time_s"], r["measured_n"], r["target_n"]) for r in rows if r["measured_n"] is not None]


def within(measured: dict[str, float], target: dict[str, float], share: float) -> bool:
    return all(abs(float(measured[f]) - float(v)) <= share * float(v) for f, v in target.items())


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    import py_trees

    from drivers import make_cell
    from vfgrasp_bt.app.commands.run import cell_config_for
    from vfgrasp_bt.app.recipe.loader import load_recipe_with_overrides
    from vfgrasp_bt.app.runner import RunOptions, run_recipe

    py_trees.blackboard.Blackboard.clear()
    recipe = load_recipe_with_overrides(TREES / "adaptive.yaml", {"density_g_cm3": 1.0})
    cell = make_cell(cell_config_for("sim", recipe, "toy_cupcake", 0))
    run_dir = tmp_path_factory.mktemp("adaptive") / "toy_cupcake-0"
    result = run_recipe(recipe, cell, RunOptions(run_dir=run_dir, quiet=True, frames_every=0,
                                                 handle_signals=False, timeout_s=30.0))
    return result, force_series(run_dir / "log.mcap")


def stage(summary: dict, tag: str) -> dict:
    return next(s for s in summary["stages"] if s["tag"] == tag and s["first_running_s"] is not None)


def test_the_pick_and_place_succeeds_by_ground_truth(run):
    result, _ = run
    truth = result.summary["ground_truth"]
    assert result.ok, result.reason
    assert truth["lifted"] and truth["placed"] and not truth["dropped"] and not truth["damaged"], truth


def test_the_servo_settles_within_10_percent_in_under_half_a_second(run):
    result, series = run
    start_s = stage(result.summary, "force_hold")["first_running_s"]
    on = [(t, within(m, tg, TOLERANCE)) for t, m, tg in series if tg and t >= start_s]
    settled_s = next(on[i][0] for i in range(len(on) - SETTLE_TICKS + 1)
                     if all(ok for _, ok in on[i:i + SETTLE_TICKS]))
    assert settled_s - start_s < 0.5, f"settled after {settled_s - start_s:.3f} s"


def test_the_force_stays_in_band_through_the_lift(run):
    result, series = run
    lift = stage(result.summary, "lift")
    during = [(t, m, tg) for t, m, tg in series if lift["first_running_s"] <= t <= lift["ended_s"]]
    assert len(during) > 10 and all(tg for _, _, tg in during), "the servo ran through the lift"
    worst = max(abs(float(m[f]) - float(v)) / float(v) for _, m, tg in during for f, v in tg.items())
    assert worst <= LIFT_BAND, f"force off its target by {100 * worst:.1f} % during the lift"


def test_the_force_plot_is_in_the_run_folder(run):
    result, _ = run
    assert "images/force.png" in result.summary["plots"]
    assert (result.run_dir / "images" / "force.png").stat().st_size > 1000
