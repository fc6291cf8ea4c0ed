"""Where recipes live: the recipe roots, in the order `extends:` and `include:` look in them.

1. the recipe's own root: the nearest ancestor folder named `trees` of the top recipe, else its folder;
2. the search path: the folders given with `--root DIR` (in order), then those in the environment
   variable `VFGRASP_TREES` (a `:`-separated list);
3. the built-in `trees/` (source checkout or installed wheel).

A user's folder of recipes can so extend and include the shipped bases and subtrees, and shadow
one by a file of the same relative name. Files are only read from inside a root.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
from collections.abc import Sequence
from pathlib import Path

from vfgrasp_bt.core.errors import RecipeError, did_you_mean

TREES_PACKAGE = "vfgrasp_bt.trees"
ENV_VAR = "VFGRASP_TREES"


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


def add_root_option(parser: argparse.ArgumentParser) -> None:
    """`--root DIR` (repeatable) for a command that loads recipes: `args.root` is the list given."""
    parser.add_argument("--root", metavar="DIR", action="append", default=[],
                        help=f"a folder of recipes searched for the recipe name and for extends / include, after the "
                             f"recipe's own folder and before ${ENV_VAR} and the built-in trees (repeatable)")


def search_path(roots: Sequence[str | os.PathLike[str]] = ()) -> list[Path]:
    """The folders searched after a recipe's own root: `roots` (the `--root` options), then
    `$VFGRASP_TREES`, then the built-in trees; resolved, each once. A folder that does not exist
    is an error naming where it was given."""
    given = [(Path(r), f"--root {r}") for r in roots]
    given += [(Path(e), f"{ENV_VAR}={os.environ[ENV_VAR]}") for e in os.environ.get(ENV_VAR, "").split(os.pathsep) if e]
    out: list[Path] = []
    for folder, where in given:
        if not folder.is_dir():
            raise RecipeError.at(where, f"no such folder '{folder}' (a folder of recipes to search)")
        out.append(folder.resolve())
    out.append(trees_root().resolve())
    return list(dict.fromkeys(out))


def recipe_roots(recipe: Path, roots: Sequence[str | os.PathLike[str]] = ()) -> list[Path]:
    """Every root for `recipe`, in search order: its own root, then `search_path(roots)`. A recipe
    path the file system cannot follow (a symlink loop, a name too long) has its folder as its own
    root; reading the file reports why."""
    try:
        own = default_root(recipe)
    except (OSError, RuntimeError, ValueError):
        own = Path(os.path.abspath(recipe)).parent
    return list(dict.fromkeys([own, *search_path(roots)]))


def builtin_recipes() -> list[Path]:
    """Every recipe file under the built-in trees (subtrees and bases included)."""
    root = trees_root()
    return sorted(p for p in root.rglob("*.yaml") if p.is_file())


def find_recipe(name_or_path: str | os.PathLike[str], roots: Sequence[str | os.PathLike[str]] = ()) -> Path:
    """A path is used as given; a bare name ('sausage', 'examples/01_pick') is looked up in the
    search path (`search_path(roots)`: the --root folders, $VFGRASP_TREES, the built-in trees), the
    first folder that has it wins; a unique file name below a folder ('01_pick') is found too."""
    p = Path(name_or_path)
    try:
        if p.exists() or p.suffix in (".yaml", ".yml"):
            return p
    except (OSError, ValueError):  # a name the file system refuses (too long, a NUL byte): the loader says why
        return p
    folders = search_path(roots)
    for folder in folders:
        candidate = folder / f"{name_or_path}.yaml"
        if candidate.is_file():
            return candidate
    names: list[str] = []
    for folder in folders:
        mine = [str(q.relative_to(folder).with_suffix("")) for q in sorted(folder.rglob("*.yaml")) if q.is_file()]
        matches = [n for n in mine if Path(n).name == str(name_or_path)]
        if len(matches) == 1:
            return folder / f"{matches[0]}.yaml"
        names += [*mine, *(Path(n).name for n in mine)]
    looked = ", ".join(f"{display(f)}/" for f in folders)
    raise RecipeError.at(str(name_or_path), f"no such recipe file, nor a recipe of that name in {looked}"
                                            f"{did_you_mean(str(name_or_path), dict.fromkeys(names))}")
