"""`vfgrasp run RECIPE --cell NAME|PATH`: run a recipe on a cell (the simulated cell by default)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from vfgrasp_bt.core.errors import CellConfigError, Location, ObjectFileError, Problem


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run a recipe on a cell",
                       description="Run a recipe (a path, or the name of a built-in recipe under trees/) "
                                   "on a cell: the simulated cell by default, `--cell lab.yaml` for hardware.")
    p.add_argument("recipe", help="recipe file or built-in name, e.g. sausage or trees/sausage.yaml")
    p.add_argument("--cell", default="sim", help="cell config: a name under drivers/cells/ or a path (default sim)")
    p.add_argument("--object", metavar="NAME|FILE",
                   help="simulated cell: the item to place, a catalogue name (`vfgrasp sim objects`) or a path to "
                        "an object YAML file, e.g. one `vfgrasp sim generate` wrote (default: the recipe's object.sim)")
    p.add_argument("--seed", type=int, help="simulated cell: random seed (placement, noise)")
    p.add_argument("--timeout-s", type=float, default=120.0, help="stop after this much cell time (default 120)")
    p.add_argument("--run-dir", type=Path, help="run folder (default runs/<time>-<recipe>)")
    p.add_argument("--frames-every", type=int, default=1,
                   help="record every Nth camera frame into the run log (0: none; default 1)")
    p.add_argument("--image-format", choices=("png", "jpeg"), default="png",
                   help="colour frames in the run log: png (lossless, what a replay needs; default) or jpeg")
    p.add_argument("--live", nargs="?", type=int, const=8765, metavar="PORT",
                   help="serve the run's channels to Foxglove over WebSocket on 127.0.0.1:PORT (default 8765) "
                        "while it goes")
    p.add_argument("--tree", action="store_true",
                   help="draw the tree with each node's status in the terminal, again whenever a status changes")
    p.add_argument("--quiet", action="store_true",
                   help="no progress and no summary: only the exit code, and one line when a device, the run "
                        "record or the safe state failed")
    p.add_argument("--json", action="store_true",
                   help="print the run summary as JSON on stdout (the text summary then goes to stderr)")
    p.set_defaults(func=run)


def resolve_recipe(name: str) -> Path:
    p = Path(name)
    if p.exists() or p.suffix in (".yaml", ".yml"):
        return p
    from vfgrasp_bt.app.recipe.paths import trees_root

    builtin = trees_root() / f"{name}.yaml"
    return builtin if builtin.exists() else p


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


ABNORMAL = ("device_error", "record_error", "error")
"""Outcomes that `--quiet` still reports in one line (a failed safe state too)."""


def report(result: Any, quiet: bool, as_json: bool) -> None:
    """The run's result: the summary on stdout (JSON with --json, the text then on stderr); with
    --quiet only one line on stderr when something other than the recipe went wrong."""
    from vfgrasp_bt.app.record import to_jsonable
    from vfgrasp_bt.app.run_summary import summary_text

    s = result.summary
    if quiet:
        problems = (s.get("safe_state") or {}).get("problems") or []
        if result.outcome in ABNORMAL:
            kind = "device error" if result.outcome == "device_error" else "error"
            print(f"{kind}: {result.reason}", file=sys.stderr)
        if problems:
            print(f"safe state FAILED: {'; '.join(problems)}", file=sys.stderr)
    else:
        print(summary_text(s, result.run_dir), file=sys.stderr if as_json else sys.stdout, flush=True)
    if as_json:
        json.dump(to_jsonable(s), sys.stdout, indent=2)
        print()


def run(args: argparse.Namespace) -> int:
    from drivers import make_cell
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.runner import RunOptions, run_recipe

    recipe = load_recipe(resolve_recipe(args.recipe))
    cell = make_cell(cell_config_for(args.cell, recipe, args.object, args.seed))
    options = RunOptions(timeout_s=args.timeout_s, run_dir=args.run_dir, frames_every=args.frames_every,
                         image_format=args.image_format, quiet=args.quiet, live_port=args.live,
                         tree_view=args.tree)
    result = run_recipe(recipe, cell, options)
    report(result, args.quiet, args.json)
    return 0 if result.ok else 2
