"""`vfgrasp runs`: the run folders as a table, newest first, filtered; --html writes the pages."""

from __future__ import annotations

import json

from vfgrasp_bt.app import cli
from vfgrasp_bt.app.recipe.paths import trees_root


def make_runs(tmp_path):
    root = tmp_path / "runs"
    ok = ["run", str(trees_root() / "examples/01_wait.yaml"), "--cell", "mock", "--quiet"]
    assert cli.main([*ok, "--run-dir", str(root / "a")]) == 0
    bad = tmp_path / "slow.yaml"
    bad.write_text("recipe: slow\nversion: 1\ntree:\n  move: {to: {x_mm: 0, y_mm: 300, z_mm: 100}, "
                   "speed_mm_s: 5, timeout_s: 0.2}\n")
    assert cli.main(["run", str(bad), "--cell", "mock", "--quiet", "--run-dir", str(root / "b")]) == 2
    return root


def test_lists_newest_first_and_filters(tmp_path, capsys):
    root = make_runs(tmp_path)
    capsys.readouterr()
    assert cli.main(["runs", str(root), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["run"], r["outcome"]) for r in rows] == [("b", "failure"), ("a", "success")]
    assert rows[0]["reason"] == "move: arm did not arrive within 0.2 s"
    assert cli.main(["runs", str(root), "--json", "--outcome", "success"]) == 0
    assert [r["run"] for r in json.loads(capsys.readouterr().out)] == ["a"]
    assert cli.main(["runs", str(root)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split()[:4] == ["run", "recipe", "object", "outcome"] and out[1].startswith("b ")


def test_html_pages_and_a_missing_folder(tmp_path, capsys):
    root = make_runs(tmp_path)
    (root / "a" / "report.html").unlink()
    assert cli.main(["runs", str(root), "--html"]) == 0
    assert (root / "a" / "report.html").is_file()
    assert cli.main(["runs", str(tmp_path / "nope")]) == 1
    assert "no such folder of runs" in capsys.readouterr().err
