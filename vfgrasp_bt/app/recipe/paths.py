"""Where recipes live: the built-in `trees/` (source checkout or installed wheel) and a recipe's root.

The root bounds `include:` and `extends:`: a recipe may only pull in files under it. By default it
is the nearest ancestor folder named `trees` of the top recipe, else the top recipe's folder.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

from vfgrasp_bt.core.errors import RecipeError, did_you_mean

TREES_PACKAGE = "vfgrasp_bt.trees"


def trees_root() -> Path:
    """The built-in recipes: the package data of an installed wheel, or `trees/` of a checkout."""
    try:
        spec = importlib.util.find_spec(TREES_PACKAGE)
    except (ModuleNotFoundError, ValueError):
        spec = None
    # a namespace package (no __init__.py): its folder is its search location
    for location in (spec.submodule_search_locations or []) if spec is not None else []:
        if Path(location).is_dir():
            return Path(location)
    src = Path(__file__).resolve().parents[3] / "trees"
    if src.is_dir():
        return src
    raise FileNotFoundError("the built-in recipes (trees/) are missing from this installation")


def default_root(recipe: Path) -> Path:
    """The nearest ancestor named `trees` of `recipe`, else the folder holding it."""
    recipe = recipe.resolve()
    for parent in recipe.parents:
        if parent.name == "trees":
            return parent
    return recipe.parent


def display(path: Path) -> str:
    """How a file is named in messages: relative to the working directory when below it."""
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return str(path)
    return str(path) if rel.startswith("..") else rel


def builtin_recipes() -> list[Path]:
    """Every recipe file under the built-in trees (subtrees and bases included)."""
    root = trees_root()
    return sorted(p for p in root.rglob("*.yaml") if p.is_file())


def find_recipe(name_or_path: str | os.PathLike[str]) -> Path:
    """A path is used as given; a bare name ('sausage', 'examples/01_pick') is looked up in the
    built-in trees."""
    p = Path(name_or_path)
    if p.exists() or p.suffix in (".yaml", ".yml"):
        return p
    root = trees_root()
    candidate = root / f"{name_or_path}.yaml"
    if candidate.is_file():
        return candidate
    names = [str(q.relative_to(root).with_suffix("")) for q in builtin_recipes()]
    matches = [n for n in names if Path(n).name == str(name_or_path)]
    if len(matches) == 1:
        return root / f"{matches[0]}.yaml"
    raise RecipeError.at(str(name_or_path), f"no such recipe file or built-in recipe"
                                            f"{did_you_mean(str(name_or_path), names)}")
