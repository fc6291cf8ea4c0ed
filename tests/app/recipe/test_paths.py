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

from vfgrasp_bt.app.recipe.paths import (
    ENV_VAR,
    default_root,
    display,
    find_recipe,
    recipe_roots,
    search_path,
    trees_root,
)
from vfgrasp_bt.core.errors import RecipeError

REPO = Path(__file__).resolve().parents[3]


def test_default_root_is_the_nearest_trees_folder(tmp_path):
    (tmp_path / "trees/examples").mkdir(parents=True)
    assert default_root(tmp_path / "trees/examples/a.yaml") == (tmp_path / "trees").resolve()
    assert default_root(tmp_path / "x/a.yaml") == (tmp_path / "x").resolve()


def test_find_recipe_by_name_and_path(tmp_path):
    assert find_recipe("sausage") == trees_root() / "sausage.yaml"
    assert find_recipe(tmp_path / "mine.yaml") == tmp_path / "mine.yaml"
    with pytest.raises(RecipeError, match=r"^sausag no such recipe file, nor a recipe of that name in .*trees/ "
                                          r"\(did you mean 'sausage'\?\)$"):
        find_recipe("sausag")


def test_search_path_is_the_roots_then_the_environment_then_the_built_in_trees(tmp_path, monkeypatch):
    a, b, c = (tmp_path / n for n in "abc")
    for d in (a, b, c):
        d.mkdir()
    monkeypatch.setenv(ENV_VAR, f"{b}{os.pathsep}{os.pathsep}{c}{os.pathsep}{a}")
    assert search_path([a]) == [a.resolve(), b.resolve(), c.resolve(), trees_root().resolve()]
    monkeypatch.delenv(ENV_VAR)
    assert search_path() == [trees_root().resolve()]


def test_recipe_roots_start_with_the_recipes_own(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "lib").mkdir()
    assert recipe_roots(tmp_path / "mine/r.yaml", [tmp_path / "lib"]) == [
        (tmp_path / "mine").resolve(), (tmp_path / "lib").resolve(), trees_root().resolve()]


def test_a_missing_folder_on_the_search_path_is_named(tmp_path, monkeypatch):
    with pytest.raises(RecipeError, match=rf"^--root {tmp_path}/nope no such folder '{tmp_path}/nope'"):
        search_path([tmp_path / "nope"])
    monkeypatch.setenv(ENV_VAR, f"{tmp_path}/gone")
    with pytest.raises(RecipeError, match=rf"^{ENV_VAR}={tmp_path}/gone no such folder '{tmp_path}/gone'"):
        search_path()


def test_a_name_is_found_on_the_search_path_first_folder_first(tmp_path, monkeypatch):
    mine, env = tmp_path / "mine", tmp_path / "env"
    (mine / "lines").mkdir(parents=True)
    env.mkdir()
    (mine / "lines" / "glazed.yaml").write_text("recipe: glazed\n")
    (env / "glazed.yaml").write_text("recipe: env\n")
    (env / "sausage.yaml").write_text("recipe: mine\n")
    monkeypatch.setenv(ENV_VAR, str(env))
    assert find_recipe("glazed") == env.resolve() / "glazed.yaml"
    assert find_recipe("lines/glazed", [mine]) == mine.resolve() / "lines/glazed.yaml"
    assert find_recipe("sausage") == env.resolve() / "sausage.yaml"  # shadows the built-in one
    monkeypatch.delenv(ENV_VAR)
    assert find_recipe("glazed", [mine]) == mine.resolve() / "lines/glazed.yaml"  # a unique file name below
    with pytest.raises(RecipeError) as e:
        find_recipe("glazd", [mine])
    assert str(e.value) == (f"glazd no such recipe file, nor a recipe of that name in {mine.resolve()}/, "
                            f"{display(trees_root().resolve())}/ (did you mean 'glazed'?)")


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
