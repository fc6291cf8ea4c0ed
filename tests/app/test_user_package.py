"""A user's package outside this repository: it adds a stage through the `vfgrasp_bt.behaviours`
entry point, tests it with the pytest plugin's fixtures, and runs a recipe of its own folder that
extends the shipped `base/food.yaml`.

Installing it with pip would write the same entry point metadata into the venv; here it goes into a
`*.dist-info` folder on a temporary path (what `importlib.metadata`, and so the behaviour registry,
reads), generated from the package's own pyproject.toml, so the venv is left as it was.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

STAGE = (Path(__file__).parent / "close_to_stage.py").read_text()  # the stage as a user writes it

TESTS = '''\
import pytest
from py_trees.common import Status

from behaviours.registry import default_registry
from glaze_line.close_to import CloseTo
from vfgrasp_bt.app.pytest_plugin import tick_until
from vfgrasp_bt.core.errors import DeviceFault


def test_the_entry_point_registers_the_stage():
    assert default_registry().get("close_to") is CloseTo


def test_close_to_reaches_its_closure(mock_cell):
    stage = CloseTo(closure=0.4)
    tick_until(stage, mock_cell, max_ticks=30)
    assert stage.status == Status.SUCCESS
    assert mock_cell.hand.commands[-1][1] == {"left": 0.4, "right": 0.4}


def test_a_hand_fault_stops_it(scripted_cell):
    cell = scripted_cell(hand_fault=(0.1, "overload"))
    with pytest.raises(DeviceFault, match="overload"):
        tick_until(CloseTo(closure=0.9), cell)
'''

RECIPE = """\
recipe: glazed
version: 1
description: Close to the glazing closure, then open.
extends: base/food.yaml
params:
  glaze_closure: 0.3
tree:
  sequence:
    memory: true
    children:
      - close_to: {closure: $glaze_closure}
      - release: {}
"""

PYPROJECT = """\
[project]
name = "glaze-line"
version = "0.1.0"
dependencies = ["vfgrasp-bt"]

[project.entry-points."vfgrasp_bt.behaviours"]
close_to = "glaze_line.close_to:CloseTo"
"""


def make_package(root: Path) -> tuple[Path, dict[str, str]]:
    """The user's project folder and the environment that has it 'installed'."""
    project = root / "glaze-line"
    for rel, text in {"pyproject.toml": PYPROJECT, "glaze_line/__init__.py": "", "glaze_line/close_to.py": STAGE,
                      "tests/test_close_to.py": TESTS, "trees/glazed.yaml": RECIPE}.items():
        (project / rel).parent.mkdir(parents=True, exist_ok=True)
        (project / rel).write_text(text)
    meta = tomllib.loads(PYPROJECT)["project"]
    info = root / "site" / f"glaze_line-{meta['version']}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {meta['name']}\nVersion: {meta['version']}\n")
    groups = meta["entry-points"]
    (info / "entry_points.txt").write_text("".join(
        f"[{group}]\n" + "".join(f"{k} = {v}\n" for k, v in eps.items()) for group, eps in groups.items()))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(project), str(root / "site")])}
    return project, env


def test_a_user_package_adds_tests_and_runs_its_own_stage(tmp_path):
    project, env = make_package(tmp_path)
    tests = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests"], cwd=project,
                           env=env, capture_output=True, text=True, timeout=300)
    assert tests.returncode == 0, tests.stdout + tests.stderr
    assert "3 passed" in tests.stdout

    cli = [sys.executable, "-m", "vfgrasp_bt.app.cli"]
    check = subprocess.run([*cli, "validate", "trees/glazed.yaml"], cwd=project, env=env, capture_output=True,
                           text=True, timeout=120)
    assert check.returncode == 0, check.stderr
    assert check.stdout.strip() == "trees/glazed.yaml: ok (recipe 'glazed', 3 nodes)"

    run = subprocess.run([*cli, "run", "trees/glazed.yaml", "--cell", "mock", "--run-dir", str(tmp_path / "run"),
                          "--quiet", "--json"], cwd=project, env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    summary = json.loads(run.stdout)
    assert summary["outcome"] == "success"
    assert [(s["name"], s["status"]) for s in summary["stages"]] == [("close_to", "success"), ("release", "success")]
    resolved = (tmp_path / "run" / "recipe.resolved.yaml").read_text()
    assert "base/food.yaml" in resolved  # the shipped base it extends
