"""The recipes bench's reading of a run folder (no simulation)."""

from __future__ import annotations

import json

from vfgrasp_bt.app.bench.recipes import PRODUCTS, damage_limit_n, run_details
from vfgrasp_bt.app.recipe.paths import trees_root


def test_run_details_take_the_last_decision_and_count_reactions(tmp_path):
    assert run_details(tmp_path) == {}
    decisions = [{"kind": "grasp_complete", "values": {"index": "ifg2", "value": 9.0, "threshold": 8.0}},
                 {"kind": "regrasp", "values": {}},
                 {"kind": "grasp_complete", "values": {"index": "ifg4", "value": 0.2, "threshold": 0.15}},
                 {"kind": "tighten", "values": {}}, {"kind": "tighten", "values": {}}]
    (tmp_path / "summary.json").write_text(json.dumps({"decisions": decisions}))
    assert run_details(tmp_path) == {"index": "ifg4", "index_value": 0.2, "threshold": 0.15, "regrasps": 1,
                                     "tightens": 2}


def test_every_product_has_a_recipe_and_a_damage_limit():
    for name in PRODUCTS:
        assert (trees_root() / f"{name}.yaml").is_file()
    assert damage_limit_n("potato_chip") == 3.0


def test_a_row_takes_the_limit_ground_truth_judged_with(tmp_path):
    from vfgrasp_bt.app.bench.recipes import recipe_row

    run = {"success": True, "outcome": "success", "reason": "", "peak_pad_force_n": {"left": 1.0, "right": 2.5},
           "wall_s": 1.0}
    plain = recipe_row("potato_chip", "potato_chip", 0, run, tmp_path)
    assert plain["limit_n"] == 3.0 and plain["peak_pad_force_n"] == 2.5 and "randomised" not in plain
    drawn = {"max_pad_force_n": {"file": 3.0, "drawn": 2.4}}
    row = recipe_row("potato_chip", "potato_chip", 0, {**run, "randomised": drawn}, tmp_path)
    assert row["limit_n"] == 2.4 and row["randomised"] == drawn
