"""`vfgrasp run RECIPE --cell NAME|PATH`: run a recipe on a cell (the simulated cell by default)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.recipe.paths import add_root_option
from vfgrasp_bt.core.errors import CellConfigError, Location, ObjectFileError, Problem


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run a recipe on a cell",
                       description="Run a recipe (a path, or the name of a built-in recipe under trees/) "
                                   "on a cell: the simulated cell by default, `--cell lab.yaml` for hardware.")
    p.add_argument("recipe", help="recipe file or built-in name, e.g. sausage or trees/sausage.yaml")
    add_root_option(p)
    p.add_argument("--cell", default="sim", help="cell config: a name under drivers/cells/ or a path (default sim)")
    p.add_argument("--object", metavar="NAME|FILE",
                   help="simulated cell: the item to place, a catalogue name (`vfgrasp sim objects`) or a path to "
                        "an object YAML file, e.g. one `vfgrasp sim generate` wrote (default: the recipe's object.sim)")
    p.add_argument("--seed", type=int, help="simulated cell: random seed (placement, noise)")
    p.add_argument("--timeout-s", type=float, default=120.0, help="stop after this much cell time (default 120)")
    p.add_argument("--run-dir", type=Path, help="run folder (default runs/<time>-<recipe>)")
    p.add_argument("--frames-every", type=int, default=1,
                   help="record every Nth camera frame into the run log (0: none; default 1)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--json", action="store_true", help="print the run summary as JSON on stdout")
    p.set_defaults(func=run)


def check_object(name: str) -> None:
    """Load the --object item now, so that a wrong name or a missing file is blamed on the option
    (a mistake inside an object file keeps its file:line:column)."""
    from drivers.sim.catalogue import load_object

    try:
        load_object(name)
    except ObjectFileError as e:
        if len(e.problems) == 1 and e.problems[0].location.file == name and not e.problems[0].location.line:
            raise ObjectFileError(Problem(Location(f"--object {name}:"), e.problems[0].message,
                                          key="object")) from None
        raise


def cell_config_for(cell: str, recipe: Any, object_name: str | None, seed: int | None) -> dict[str, Any]:
    from drivers.cell import load_cell_config

    config = load_cell_config(cell)
    if config.get("kind") == "sim":
        if object_name:
            check_object(object_name)
        obj = object_name or (recipe.object or {}).get("sim")
        if obj:
            config["object"] = obj
        if seed is not None:
            config["seed"] = seed
    elif object_name or seed is not None:
        raise CellConfigError.at(str(config.get("_path", cell)),
                                 "--object and --seed apply to the simulated cell only")
    return config


def run(args: argparse.Namespace) -> int:
    from drivers import make_cell
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import find_recipe
    from vfgrasp_bt.app.runner import RunOptions, run_recipe

    recipe = load_recipe(find_recipe(args.recipe, args.root), roots=args.root)
    cell = make_cell(cell_config_for(args.cell, recipe, args.object, args.seed))
    options = RunOptions(timeout_s=args.timeout_s, run_dir=args.run_dir, frames_every=args.frames_every,
                         quiet=args.quiet)
    result = run_recipe(recipe, cell, options)
    if args.json:
        from vfgrasp_bt.app.record import to_jsonable

        json.dump(to_jsonable(result.summary), sys.stdout, indent=2)
        print()
    return 0 if result.ok else 2
