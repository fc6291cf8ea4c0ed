"""in_hand_shift beside force_hold on the simulated cell (toy cupcake, seed 0).

Acceptance of issue 7: an in-hand shift of 10 mm lands within 2 mm, the grip force kept within
20 % of its target. Three otherwise identical runs of a recipe that extends trees/adaptive.yaml
(grasp, stiffness probe, force hold, lift 30 mm, then the shift beside the force servo): 0 mm,
+10 mm and -10 mm. The landing is judged by the sim's ground truth (object position relative to
the TCP at the end, against the 0 mm run); the force from what the runner logged (log.mcap:
/force per tick, measured and target) over the shift stage's ticks.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

pytestmark = pytest.mark.sim

TREES = Path(__file__).resolve().parents[2] / "trees"
LANDING_MM = 2.0
FORCE_BAND = 0.20

HOLD = ("force_hold: {allowed_strain: $allowed_strain, friction: $friction, accel_m_s2: $lift_accel_m_s2, "
        "max_force_n: $max_force_n, fallback: carry, infeasible: spare, current_ma: 1000")


def recipe_text(distance_mm: float) -> str:
    return f"""recipe: shift_{distance_mm:+g}
version: 1
extends: adaptive.yaml
object: {{sim: toy_cupcake}}
tree:
  sequence:
    memory: true
    children:
      - include: subtrees/prepare.yaml
        with: {{grasp_pose: $grasp_pose}}
      - close_until_contact: {{speed: $contact_speed, stall_frames: $contact_stall_frames}}
      - estimate_stiffness: {{probe_force_n: $probe_force_n, max_strain: $probe_strain}}
      - timeout:
          duration_s: 1.5
          child:
            {HOLD}, duration_s: 0.2}}
      - parallel:
          policy: success_on_one
          children:
            - lift: {{lift_mm: 30, disturbance: none, drop_px: 40, on_detection: ignore}}
            - {HOLD}}}
      - parallel:
          policy: success_on_one
          children:
            - in_hand_shift: {{distance_mm: {distance_mm:g}}}
            - {HOLD}}}
      - wait: {{duration_s: 0.3}}
"""


def force_series(log: Path) -> list[tuple[float, dict[str, float], dict[str, float] | None]]:
    """(time s, measured N per finger, target N per finger or None) for every tick of a run."""
    from mcap.reader import make_reader

    with log.open("rb") as f:
        rows = [json.loads(msg.data) for _s, _c, msg in make_reader(f).iter_messages(topics=["/force"])]
    return [(r["cell_time_s"], r["measured_n"], r["target_n"]) for r in rows if r["measured_n"] is not None]


def relative_mm(truth: dict) -> float:
    """The object's x relative to the TCP (world x is the closing axis at r = 0)."""
    return float(truth["object_pose"]["x_mm"]) - float(truth["arm_pose"][0])


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    import py_trees

    from drivers import make_cell
    from vfgrasp_bt.app.commands.run import cell_config_for
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.runner import RunOptions, run_recipe

    out = {}
    for d in (0.0, 10.0, -10.0):
        base = tmp_path_factory.mktemp(f"shift{d:+g}")
        shutil.copytree(TREES, base / "trees")  # the recipe root: extends and includes stay inside it
        path = base / "trees" / "shift.yaml"
        path.write_text(recipe_text(d))
        py_trees.blackboard.Blackboard.clear()
        recipe = load_recipe(path)
        cell = make_cell(cell_config_for("sim", recipe, "toy_cupcake", 0))
        result = run_recipe(recipe, cell, RunOptions(run_dir=base / "run", quiet=True, frames_every=0,
                                                     handle_signals=False, timeout_s=30))
        out[d] = (result, base / "run")
    return out


def test_the_reference_run_holds_the_object(runs):
    result, _ = runs[0.0]
    assert result.outcome == "success", result.reason
    assert result.summary["ground_truth"]["held"]


@pytest.mark.parametrize("distance_mm", [10.0, -10.0])
def test_shift_lands_within_2_mm_with_the_grip_force_kept(runs, distance_mm):
    result, run_dir = runs[distance_mm]
    assert result.outcome == "success", result.reason
    truth, ref = result.summary["ground_truth"], runs[0.0][0].summary["ground_truth"]
    assert truth["held"]
    moved = relative_mm(truth) - relative_mm(ref)
    assert moved == pytest.approx(distance_mm, abs=LANDING_MM), f"moved {moved:+.2f} mm by ground truth"
    (shifted,) = [e for e in result.summary["decisions"] if e["kind"] == "shifted"]
    assert shifted["values"]["measured_by"] == "vision"
    stage = next(s for s in result.summary["stages"] if s["tag"] == "in_hand_shift")
    ticks = [(m, tg) for t, m, tg in force_series(run_dir / "log.mcap")
             if stage["first_running_s"] <= t <= stage["ended_s"] and tg]
    assert len(ticks) >= 10, "the shift took ticks under the force servo"
    worst = max(abs(m[f] - v) / v for m, tg in ticks for f, v in tg.items())
    assert worst <= FORCE_BAND, f"grip force {100 * worst:.1f} % off its target during the shift"
