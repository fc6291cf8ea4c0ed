"""`vfgrasp explain`: an overridden value shows its origin file and line, and what it replaced."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vfgrasp_bt.app.cli import main


@pytest.fixture
def recipes(tmp_path: Path, monkeypatch) -> Path:
    (tmp_path / "trees/base").mkdir(parents=True)
    (tmp_path / "trees/subtrees").mkdir()
    (tmp_path / "trees/base/food.yaml").write_text(
        "limits:\n  max_current_ma: 400\n  max_closure: 0.9\nparams:\n  dwell: 0.5\n")
    (tmp_path / "trees/subtrees/pause.yaml").write_text(
        "subtree: pause\nparams: {d: 0.2}\ntree: {wait: {duration_s: $d}}\n")
    (tmp_path / "trees/sausage.yaml").write_text(
        "recipe: sausage\nextends: base/food.yaml\nlimits:\n  max_current_ma: 350\nparams:\n  dwell: 0.7\n"
        "tree:\n  sequence:\n    memory: true\n    children:\n      - wait: {duration_s: $dwell}\n"
        "      - include: subtrees/pause.yaml\n        with: {d: 0.3}\n")
    monkeypatch.chdir(tmp_path)
    return tmp_path / "trees/sausage.yaml"


def test_overridden_value_shows_origin_and_what_it_replaced(recipes, capsys):
    assert main(["explain", "trees/sausage.yaml"]) == 0
    lines = {ln.split()[0]: ln for ln in capsys.readouterr().out.splitlines()[1:]}
    assert lines["limits.max_current_ma"].split()[1:] == [
        "350.0", "mA", "trees/sausage.yaml:4:19", "(overrides", "400", "at", "trees/base/food.yaml:2:19)"]
    assert lines["limits.max_closure"].split()[1:] == ["0.9", "trees/base/food.yaml:3:16"]
    assert lines["limits.min_closure"].split()[1:] == ["0.0", "default"]
    assert lines["tree/sequence[0]/wait.duration_s"].split()[1:] == [
        "0.7", "s", "trees/sausage.yaml:6:10", "via", "$dwell", "at", "trees/sausage.yaml:11:28"]
    assert lines["tree/sequence[1]/pause/wait.duration_s"].split()[1:] == [
        "0.3", "s", "trees/sausage.yaml:13:19", "via", "$d", "at", "trees/subtrees/pause.yaml:3:27"]


def test_json(recipes, capsys):
    assert main(["explain", "--json", "trees/sausage.yaml"]) == 0
    data = json.loads(capsys.readouterr().out)
    row = next(p for p in data["parameters"] if p["key"] == "limits.max_current_ma")
    assert row["value"] == 350.0 and row["unit"] == "mA"
    assert row["origin"] == {"file": "trees/sausage.yaml", "line": 4, "column": 19}
    assert row["overridden"] == [{"value": 400, "origin": {"file": "trees/base/food.yaml", "line": 2,
                                                           "column": 19}}]
    assert len(data["files"]) == 3


def test_a_wrong_recipe_exits_1(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("recipe: b\ntree: {wiat: {}}\n")
    assert main(["explain", str(bad)]) == 1
    assert "unknown behaviour 'wiat' (did you mean 'wait'?)" in capsys.readouterr().err
