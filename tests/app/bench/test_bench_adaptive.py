"""`vfgrasp bench adaptive`'s table: per-object success, stiffness spread and servo settle times."""

from __future__ import annotations

import json

import pytest

from vfgrasp_bt.app.bench.adaptive import spread, summarise
from vfgrasp_bt.app.cli import main


def _row(obj, seed, success, settle, modulus=None, reason=""):
    return {"object": obj, "seed": seed, "success": success, "reason": reason, "damaged": False,
            "stiffness_n_per_mm": 1.0 if modulus else None, "modulus_pa": modulus, "class": "soft",
            "settle_time_s": settle}


def test_summary_counts_successes_and_reports_settle_median_and_max():
    rows = [_row("tofu", 0, True, 0.3, 2e4), _row("tofu", 1, True, 0.5, 3e4),
            _row("tofu", 2, False, None, None, reason="dropped"), _row("egg", 0, True, 0.7)]
    tofu, egg = summarise(rows)
    assert (tofu["successes"], tofu["runs"]) == (2, 3)
    assert tofu["settle_median_s"] == 0.5 and tofu["settle_max_s"] == 0.5
    assert tofu["failures"] == ["dropped"]
    assert tofu["modulus_spread"] == spread([2e4, 3e4]) == 0.5
    assert egg["settle_median_s"] == egg["settle_max_s"] == 0.7


def test_an_object_whose_servo_never_settled_has_no_settle_figures():
    (only,) = summarise([_row("chip", 0, False, None, reason="dropped")])
    assert only["settle_median_s"] is None and only["settle_max_s"] is None


def test_a_family_item_runs_randomised_and_its_row_says_what_was_drawn(capsys):
    code = main(["bench", "adaptive", "--family", "baked_fragile", "--count", "1", "--seeds", "1", "--no-calibrate",
                 "--timeout-s", "40", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code in (0, 2)
    (run,) = out["runs"]
    assert run["object"] == "baked_fragile_s0_0" and run["seed"] == 0
    drawn = run["randomised"]
    assert drawn["seed"] == 0 and drawn["max_pad_force_n"]["drawn"] != pytest.approx(drawn["max_pad_force_n"]["file"])
    assert out["families"] == [{"family": "baked_fragile", "items": 1, "runs": 1, "successes": int(run["success"])}]


def test_the_hand_calibration_before_the_bench_keeps_its_lines_off_stdout(capsys, tmp_path):
    # `--json` without `--no-calibrate` must still print JSON alone on stdout
    from vfgrasp_bt.app.bench.adaptive import calibrate_hand

    out = calibrate_hand(tmp_path / "sim.hand.yaml")
    captured = capsys.readouterr()
    assert out.exists() and captured.out == ""
    assert f"wrote {out}" in captured.err
