"""A simulated-cell install without the lab extra: with the vendor SDKs (pyrealsense2, dynamixel-sdk)
unimportable, every module of the three packages imports, a recipe runs on the simulated cell, and
the real cell's drivers say which extra to install when they need an SDK."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

PROBE = """
import importlib, json, pkgutil, sys

class NoLabSdks:
    '''Refuses the vendor SDKs, as on a machine where the lab extra is not installed.'''

    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("pyrealsense2", "dynamixel_sdk"):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None

sys.meta_path.insert(0, NoLabSdks())
import behaviours, drivers, vfgrasp_bt

modules = []
for pkg in (vfgrasp_bt, behaviours, drivers):
    for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
        importlib.import_module(info.name)
        modules.append(info.name)
assert not {"pyrealsense2", "dynamixel_sdk"} & set(sys.modules)

from vfgrasp_bt.app import cli
code = cli.main(["run", "examples/03_see_the_object", "--cell", "sim", "--run-dir", sys.argv[1], "--quiet"])

from drivers.cell import make_cell
from vfgrasp_bt.core.errors import DependencyNotInstalled
lab = make_cell("drivers/cells/lab.example.yaml")
errors = []
for start in (lab.hand.connect, lab.camera.start):
    try:
        start()
    except DependencyNotInstalled as e:
        errors.append(str(e))
print(json.dumps({"modules": modules, "code": code, "errors": errors}))
"""


@pytest.mark.sim
def test_a_sim_install_works_without_the_lab_sdks(tmp_path):
    res = subprocess.run([sys.executable, "-c", PROBE, str(tmp_path / "run")], cwd=ROOT, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    import json

    got = json.loads(res.stdout.strip().splitlines()[-1])
    assert {"drivers.realsense", "drivers.dynamixel_hand", "drivers.mg400", "vfgrasp_bt.app.cli",
            "behaviours.squeeze"} <= set(got["modules"])
    assert got["code"] == 0, "the sim recipe ran"
    assert (tmp_path / "run" / "summary.json").is_file()
    assert len(got["errors"]) == 2
    assert all("in the lab extra: pip install 'vfgrasp-bt[lab]'" in e for e in got["errors"]), got["errors"]


def test_the_sdks_are_only_in_the_lab_extra_and_every_dependency_is_bounded():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    names = [d.split(">")[0].split("<")[0].split("=")[0].strip() for d in project["dependencies"]]
    assert "pyrealsense2" not in names and "dynamixel-sdk" not in names
    assert [d.split(">")[0] for d in project["optional-dependencies"]["lab"]] == ["pyrealsense2", "dynamixel-sdk"]
    every = [*project["dependencies"], *(d for extra in project["optional-dependencies"].values() for d in extra)]
    assert all("<" in d.split(";")[0] for d in every), [d for d in every if "<" not in d.split(";")[0]]
