from __future__ import annotations

import json

import pytest

from vfgrasp_bt.app import cli
from vfgrasp_bt.app.bench import perception

SMALL = ["--frames", "6", "--resolutions", "320x180", "--points", "30"]


def test_json_report_has_stages_naive_ratio_and_targets(capsys):
    assert perception.main(["--json", *SMALL]) == 0
    out, err = capsys.readouterr()
    report = json.loads(out)
    (r,) = report["results"]
    assert (r["resolution"], r["points"]) == ("320x180", 30)
    assert set(r["roi"]) == set(perception.ROI_STAGES)
    assert set(r["naive"]) == set(perception.NAIVE_STAGES)
    for stats in (*r["roi"].values(), *r["naive"].values()):
        assert 0.0 <= stats["median_ms"] <= stats["p95_ms"]
    assert r["ratio"] == pytest.approx(r["naive"]["total"]["median_ms"] / r["roi"]["total"]["median_ms"])
    assert r["agreement"]["area_px"] == 0 and r["agreement"]["ifg3_mm"] < 0.05
    assert report["opencv_threads"] == 1 and report["frames"] == 6
    assert report["targets"] == []  # no target resolution in this run
    assert "rendering 6 frames at 320x180" in err and "[1/1] 320x180 30 points" in err


def test_table_through_the_cli_dispatcher(capsys):
    assert cli.main(["bench", "perception", "--no-naive", *SMALL]) == 0
    out, _ = capsys.readouterr()
    assert "perception latency, ms per frame: median (p95)" in out
    row = next(line for line in out.splitlines() if line.startswith("320x180"))
    assert row.count("(") == len(perception.ROI_STAGES)  # no naive columns
    assert "naive total" not in out


def test_targets_are_evaluated_for_the_target_configurations():
    results = [{"resolution": "848x480", "points": 300, "ratio": 2.0,
                "roi": {"total": {"median_ms": 2.5, "p95_ms": 6.0}}},
               {"resolution": "424x240", "points": 300, "roi": {"total": {"median_ms": 1.2, "p95_ms": 2.0}}}]
    got = {t["target"]: t["ok"] for t in perception.evaluate_targets(results, naive=True)}
    assert got == {"848x480 300 points total median <= 3.0 ms": True,
                   "848x480 300 points total p95 <= 5.0 ms": False,
                   "424x240 300 points total median <= 1.5 ms": True,
                   "848x480 300 points >= 3x faster than naive": False}


def test_bad_resolution_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as e:
        perception.main(["--resolutions", "big"])
    assert e.value.code == 2
    assert "expected WIDTHxHEIGHT, got 'big'" in capsys.readouterr().err
