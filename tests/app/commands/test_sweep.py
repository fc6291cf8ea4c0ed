"""`vfgrasp sweep`: the row-by-row table, the summary and the plot, resuming on the same folder, JSON,
and one-line errors; the case runs are a cheap stand-in here (tests/app/sweep/test_sweep_sim.py runs
the simulated cell)."""

from __future__ import annotations

import json
from typing import Any

import pytest

from vfgrasp_bt.app.cli import main
from vfgrasp_bt.app.sweep import results as R

SPEC = """\
sweep: puff-speed
recipe: cream_puff
params:
  squeeze_thresholds.ifg3: {grid: [0.3 mm, 0.6 mm]}
  squeeze_speed: {random: [0.02, 0.06]}
samples: 2
items: [cream_puff, tofu]
seeds: 2
"""


def fake(case: Any) -> dict[str, Any]:
    p = dict(case.params)
    return {"params": p, "item": case.item_label, "seed": case.seed, "cell": case.cell,
            "success": p["squeeze_speed"] < 0.04, "outcome": "success", "reason": "", "lifted": True,
            "placed": True, "dropped": False, "damaged": p["squeeze_thresholds.ifg3"] < 0.5,
            "peak_pad_force_n": 1.25, "index": "ifg3", "index_value": 0.7, "threshold": 0.6, "wall_s": 0.5}


@pytest.fixture
def spec(tmp_path, monkeypatch):
    monkeypatch.setattr(R, "run_case", fake)
    p = tmp_path / "study.yaml"
    p.write_text(SPEC)
    return p


def test_rows_stream_then_the_summary_and_the_plot(spec, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1", "--summary",
                 "--plot", str(tmp_path / "rates.png")]) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert lines[0].split()[:3] == ["case", "squeeze_thresholds.ifg3", "squeeze_speed"]
    rows = lines[1:17]
    assert len(rows) == 16 and all(len(r.split()[0]) == 8 for r in rows)
    assert rows[0].split()[1:4] == ["0.3", rows[0].split()[2], "cream_puff"]
    assert "squeeze_thresholds.ifg3 (mm)" in lines and lines[-1].split()[:2] == ["all", "16"]
    assert "sweep puff-speed: 16 cases, 16 to run on 1 worker" in captured.err
    assert "[########################] 16/16 cases" in captured.err
    assert (tmp_path / "rates.png").exists()
    assert len((out / "results.jsonl").read_text().splitlines()) == 16
    assert len((out / "results.csv").read_text().splitlines()) == 17


def test_the_same_command_again_resumes_and_runs_nothing_done(spec, tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1", "--json"]) == 0
    first = json.loads(capsys.readouterr().out)
    lines = (out / "results.jsonl").read_text().splitlines()
    (out / "results.jsonl").write_text("\n".join(lines[:9]) + "\n" + lines[9][:20])  # as a kill leaves it
    ran = []
    monkeypatch.setattr(R, "run_case", lambda case: ran.append(case.id) or fake(case))
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1", "--json"]) == 0
    captured = capsys.readouterr()
    second = json.loads(captured.out)
    assert "9 already in" in captured.err and len(ran) == 7
    assert (second["resumed"], second["ran"]) == (9, 7)
    assert second["rows"] == first["rows"] and second["summary"] == first["summary"]
    assert second["summary"]["params"]["squeeze_thresholds.ifg3"]["values"][0]["damage"] == 1.0


def test_a_wrong_spec_is_one_line_per_problem_and_exit_1(tmp_path, capsys):
    p = tmp_path / "study.yaml"
    p.write_text("recipe: cream_puff\nparams: {squeze_speed: {grid: [0.03]}}\n")
    assert main(["sweep", str(p), "--out", str(tmp_path / "out")]) == 1
    assert capsys.readouterr().err == (f"error: {p}:2:10 params.squeze_speed: the recipe has no parameter "
                                       "'squeze_speed' (did you mean 'squeeze_speed'?)\n")
    assert not (tmp_path / "out").exists()
