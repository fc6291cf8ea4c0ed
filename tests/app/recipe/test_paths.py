"""paths: recipe roots, names in messages, and the built-in recipes found from an installed wheel
(built here, installed into a throwaway venv, imported from outside the source tree)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from vfgrasp_bt.app.recipe.paths import default_root, find_recipe, trees_root
from vfgrasp_bt.core.errors import RecipeError

REPO = Path(__file__).resolve().parents[3]


def test_default_root_is_the_nearest_trees_folder(tmp_path):
    (tmp_path / "trees/examples").mkdir(parents=True)
    assert default_root(tmp_path / "trees/examples/a.yaml") == (tmp_path / "trees").resolve()
    assert default_root(tmp_path / "x/a.yaml") == (tmp_path / "x").resolve()


def test_find_recipe_by_name_and_path(tmp_path):
    assert find_recipe("sausage") == trees_root() / "sausage.yaml"
    assert find_recipe(tmp_path / "mine.yaml") == tmp_path / "mine.yaml"
    with pytest.raises(RecipeError, match=r"^sausag no such recipe file or built-in recipe \(did you mean"):
        find_recipe("sausag")


def test_the_source_tree_finds_its_recipes():
    assert (trees_root() / "sausage.yaml").is_file()


@pytest.mark.slow
def test_an_installed_wheel_finds_the_built_in_recipes(tmp_path):
    """Build the wheel, install it (no dependencies: they come from this venv) into a fresh venv
    and look for the recipes from a folder outside the source tree."""
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(REPO), "--no-deps", "-q", "-w", str(dist)],
                   check=True, capture_output=True, timeout=120)
    (wheel,) = dist.glob("vfgrasp_bt-*.whl")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=60)
    py = venv / "bin" / "python"
    site = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    # the dependencies (py_trees, numpy, ...) come from this venv, after the fresh site-packages
    Path(site, "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps", "-q",
                    str(wheel)], check=True, capture_output=True, timeout=120)
    probe = ("import json, vfgrasp_bt\nfrom vfgrasp_bt.app.recipe.paths import trees_root, builtin_recipes\n"
             "print(json.dumps({'module': vfgrasp_bt.__file__, 'root': str(trees_root()),\n"
             "  'recipes': sorted(str(p.relative_to(trees_root())) for p in builtin_recipes())}))\n")
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    res = subprocess.run([py, "-c", probe], cwd=outside, env=env, capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    found = json.loads(res.stdout)
    assert found["module"].startswith(site)
    assert found["root"].startswith(site), "the recipes must come from the wheel, not the checkout"
    expected = sorted(str(p.relative_to(REPO / "trees")) for p in (REPO / "trees").rglob("*.yaml"))
    assert found["recipes"] == expected
    res = subprocess.run([py, "-m", "vfgrasp_bt.app.cli", "validate", f"{found['root']}/**/*.yaml"], cwd=outside,
                         env=env, capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
