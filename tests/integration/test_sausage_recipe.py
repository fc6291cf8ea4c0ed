"""The sausage recipe (the README's main job) on the simulated cell, on the two seeds that showed
its two failure modes with the base settings (`vfgrasp bench recipes --recipes sausage --seeds 10`:
4/10 carried before trees/sausage.yaml set contact_stall_closure and squeeze_settle_frames):

- seed 1, the sausage 1.3 mm off centre: the base stall test stopped the first finger at its first
  touch, the second pushed the sausage into it and it rolled out between the fingers (no contact
  after 3 attempts);
- seed 3: the squeeze ended on the item's drop back onto the table (IfG3 0.82 on its 3rd frame),
  the grip that was left (~1 N a pad) let it slide 18 mm in the hand and out during the place.

Both run in one spawn pool of two processes (this machine's cores); outcomes are judged by the
sim's ground truth, which the behaviours never see.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

pytestmark = [pytest.mark.sim, pytest.mark.slow]

RECIPE = Path(__file__).resolve().parents[2] / "trees" / "sausage.yaml"
OFF_CENTRE_SEED = 1
SLID_OUT_SEED = 3
FRAME_S = 1 / 30


def run(seed: int, run_dir: str) -> dict:
    from drivers import make_cell
    from vfgrasp_bt.app.commands.run import cell_config_for
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.runner import RunOptions, run_recipe

    recipe = load_recipe(RECIPE)
    cell = make_cell(cell_config_for("sim", recipe, None, seed))
    result = run_recipe(recipe, cell, RunOptions(run_dir=Path(run_dir), quiet=True, frames_every=0,
                                                 handle_signals=False, timeout_s=60.0))
    return result.summary


@pytest.fixture(scope="module")
def summaries(tmp_path_factory) -> dict[int, dict]:
    tmp = tmp_path_factory.mktemp("sausage")
    os.environ.setdefault("MUJOCO_GL", "egl")
    # spawn, not fork: a forked child inherits the parent's threads' locks (EGL, record writers)
    with ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {seed: pool.submit(run, seed, str(tmp / f"seed-{seed}")) for seed in (OFF_CENTRE_SEED, SLID_OUT_SEED)}
        return {seed: f.result() for seed, f in futures.items()}


def kinds(summary: dict, kind: str) -> list[dict]:
    return [e for e in summary["decisions"] if e["kind"] == kind]


def assert_carried(summary: dict) -> None:
    t = summary["ground_truth"]
    assert summary["outcome"] == "success", (summary["failure_reason"], t)
    assert t["lifted"] and t["placed"] and not t["dropped"] and not t["damaged"], t


def test_an_off_centre_sausage_is_clamped_by_both_fingers_at_once_and_carried(summaries):
    s = summaries[OFF_CENTRE_SEED]
    contacts = kinds(s, "contact")
    assert {e["values"]["finger"] for e in contacts} == {"left", "right"}, contacts
    # neither finger stops at its first touch: both close until the item is clamped between them
    assert all(e["values"]["confirmed_by"] == "stall" for e in contacts), contacts
    times = [e["time_s"] for e in contacts]
    assert max(times) - min(times) <= 2 * FRAME_S + 1e-6, contacts
    assert not kinds(s, "regrasp"), "the first attempt holds it"
    assert_carried(s)


def test_the_squeeze_holds_the_sausage_without_sliding_through_the_carry(summaries):
    s = summaries[SLID_OUT_SEED]
    assert kinds(s, "grasp_complete"), "an IfG index ended the squeeze"
    assert_carried(s)
    # measured with the fix over seeds 0-9: 1.4-2.0 mm of slip in the hand; with the base settings
    # this seed slid 17.9 mm before it left the fingers (5 mm: the sim's own fall-out distance)
    assert s["ground_truth"]["slip_mm"] < 5.0, s["ground_truth"]
