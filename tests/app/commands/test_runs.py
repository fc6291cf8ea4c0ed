"""`vfgrasp runs`: the run folders as a table, newest first, filtered; --html writes the pages."""

from __future__ import annotations

import json
import os
import socket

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


def test_incomplete_and_unreadable_runs_are_listed(tmp_path, capsys):
    root = make_runs(tmp_path)
    (root / "list").mkdir()
    (root / "list" / "summary.json").write_text("[]")
    (root / "broken").mkdir()
    (root / "broken" / "summary.json").write_text('{"outcome": ')
    (root / "nosummary").mkdir()
    (root / "nosummary" / "log.mcap").write_bytes(b"")
    (root / "dead").mkdir()
    (root / "dead" / "summary.json").write_text(json.dumps({
        "recipe": "x", "outcome": "running", "pid": 2**22 + 12345, "host": socket.gethostname(),
        "cell_time_s": 1.5, "started_at_unix_s": 1.0}))
    (root / "alive").mkdir()
    (root / "alive" / "summary.json").write_text(json.dumps({
        "recipe": "x", "outcome": "running", "pid": os.getpid(), "host": socket.gethostname()}))
    (root / "not_a_run").mkdir()
    capsys.readouterr()
    assert cli.main(["runs", str(root), "--json"]) == 0
    rows = {r["run"]: r for r in json.loads(capsys.readouterr().out)}
    assert set(rows) == {"a", "b", "list", "broken", "nosummary", "dead", "alive"}
    assert rows["list"]["outcome"] == rows["broken"]["outcome"] == "unreadable"
    assert "holds a list" in rows["list"]["reason"]
    assert rows["nosummary"]["outcome"] == rows["dead"]["outcome"] == "incomplete"
    assert "after 1.5 s of cell time" in rows["dead"]["reason"]
    assert rows["alive"]["outcome"] == "running"
    out, err = capsys.readouterr()
    assert cli.main(["runs", str(root)]) == 0
    out, err = capsys.readouterr()
    assert "Traceback" not in err and "unreadable" in out and "incomplete" in out
