"""The import contract in pyproject.toml (roof -> behaviours -> drivers -> floor) holds, and it
fails when a lower layer imports a higher one."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
LINT = Path(sys.executable).with_name("lint-imports")


def _lint(cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(LINT), "--config", str(cwd / "pyproject.toml"), "--no-cache"], cwd=cwd,
                          capture_output=True, text=True, env={"PYTHONPATH": str(cwd), "PATH": "/usr/bin:/bin"})


def test_the_import_contract_holds():
    res = _lint(REPO)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "0 broken" in res.stdout


def test_the_readme_layer_map_is_the_contract():
    import re
    import tomllib

    contract = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]
    layers = next(c["layers"] for c in contract if c["id"] == "layers")
    line = re.search(r"<!-- layers: (.*?) \(", (REPO / "README.md").read_text())
    assert line is not None, "README's Layout section names the layers in a '<!-- layers: ... -->' line"
    assert [s.strip() for s in line.group(1).split(">")] == layers


def test_the_contract_catches_a_behaviour_importing_a_driver(tmp_path):
    for name in ("vfgrasp_bt", "behaviours", "drivers"):
        shutil.copytree(REPO / name, tmp_path / name, ignore=shutil.ignore_patterns("__pycache__", "*.yaml"))
    shutil.copy(REPO / "pyproject.toml", tmp_path / "pyproject.toml")
    wait = tmp_path / "behaviours" / "wait.py"
    wait.write_text(wait.read_text() + "\nfrom drivers.mock import make_mock_cell  # noqa: E402,F401\n")
    core = tmp_path / "vfgrasp_bt" / "core" / "units.py"
    core.write_text(core.read_text() + "\nimport py_trees  # noqa: E402,F401\n")
    res = _lint(tmp_path)
    assert res.returncode != 0
    assert "behaviours use the device protocols, never a driver BROKEN" in res.stdout
    assert "behaviours.wait -> drivers.mock" in res.stdout
    assert "the floor is pure: no py_trees, no device SDKs, no MuJoCo BROKEN" in res.stdout
