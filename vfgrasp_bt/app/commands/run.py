"""`vfgrasp run RECIPE --cell NAME|PATH`: run a recipe on a cell (the simulated cell by default)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.recipe.paths import add_root_option
from vfgrasp_bt.core.errors import ArgumentError, Location, ObjectFileError, Problem


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run a recipe on a cell",
                       description="Run a recipe (a path, or the name of a built-in recipe under trees/) "
                                   "on a cell: the simulated cell by default, `--cell lab.yaml` for hardware.")
    p.add_argument("recipe", help="recipe file or built-in name, e.g. sausage or trees/sausage.yaml")
    add_root_option(p)
    p.add_argument("--cell", default="sim", help="cell config: a name under drivers/cells/ or a path (default sim)")
    p.add_argument("--object", metavar="NAME|FILE",
                   help="simulated cell: the item to place, a catalogue name (`vfgrasp sim objects`) or a path to "
                        "an object YAML file, e.g. one `vfgrasp sim generate` wrote (default: a cell file's own "
                        "object:, else the recipe's object.sim, else the cell's default)")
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


def check_args(args: argparse.Namespace) -> None:
    """Refuse option values that cannot mean what they say, naming the option and the value."""
    timeout = args.timeout_s
    if not math.isfinite(timeout) or timeout <= 0:
        raise ArgumentError(f"--timeout-s {timeout:g}", "must be a finite number of seconds above 0")
    if args.seed is not None and args.seed < 0:
        raise ArgumentError(f"--seed {args.seed}", "must be >= 0")
    if args.frames_every < 0:
        raise ArgumentError(f"--frames-every {args.frames_every}", "must be >= 0 (0: no frames)")


def check_object(name: str, label: Location, prefix: str = "") -> None:
    """Load the object to be placed now, so that a wrong name or a missing file is blamed on the
    place that named it (`label`: the option, or the recipe's object.sim, with `prefix` naming the
    key); a mistake inside an object file keeps its file:line:column."""
    from drivers.sim.catalogue import load_object

    try:
        load_object(name)
    except ObjectFileError as e:
        if len(e.problems) == 1 and e.problems[0].location.file == name and not e.problems[0].location.line:
            raise ObjectFileError(Problem(label, prefix + e.problems[0].message, key="object")) from None
        raise
    except (OSError, ValueError) as e:  # a name the file system refuses (too long, a NUL byte)
        reason = e.strerror if isinstance(e, OSError) and e.strerror else str(e)
        raise ObjectFileError(Problem(label, f"{prefix}cannot read: {reason}", key="object")) from None


def _built_in(loc: Location) -> bool:
    """Whether a cell config value was set by one of the built-in cell files (drivers/cells/)."""
    from drivers.cell import CELLS_DIR

    try:
        return Path(loc.file).resolve().is_relative_to(CELLS_DIR.resolve())
    except (OSError, RuntimeError, ValueError):
        return False


def choose_object(config: Any, recipe: Any, object_name: str | None) -> tuple[str | None, str]:
    """The item the simulated cell places and why: `--object`, else a user cell file's own
    `object:`, else the recipe's `object.sim`, else the built-in cell's default (None: keep it).
    Each is checked now and a wrong one blamed where it was written."""
    from vfgrasp_bt.core.yamlsafe import LocDict

    if object_name:
        check_object(object_name, Location(f"--object {object_name}:"))
        return object_name, "--object"
    at = config.value_loc("object") if isinstance(config, LocDict) and "object" in config else None
    if at is not None and not _built_in(at):
        return None, f"the cell file's object: at {at}, which comes before the recipe's object.sim"
    obj = (recipe.object or {}).get("sim")
    if obj is not None:
        where = next((st.origin.location for st in recipe.settings if st.key == "object.sim"), None)
        label = Location(where.file, where.line, where.column) if where is not None else Location(str(recipe.path))
        if not isinstance(obj, str):
            raise ObjectFileError(Problem(label, f"object.sim must be a catalogue name or an object file, "
                                                 f"got {obj!r}", key="object.sim"))
        check_object(obj, label, f"object.sim {obj!r}: ")
        return obj, f"the recipe's object.sim at {label}"
    return None, f"the default of the cell file {at}" if at is not None else "the simulated cell's default"


def cell_config_for(cell: str, recipe: Any, object_name: str | None, seed: int | None) -> dict[str, Any]:
    """The cell config a run uses: the cell file with `--seed` and the chosen object in place; the
    reason for the object is under `_object_from` (for the progress output)."""
    from drivers.cell import load_cell_config

    config = load_cell_config(cell)
    if config.get("kind") == "sim":
        obj, why = choose_object(config, recipe, object_name)
        if obj:
            config["object"] = obj
        config["_object_from"] = why
        if seed is not None:
            config["seed"] = seed
    elif object_name or seed is not None:
        flag = f"--object {object_name}" if object_name else f"--seed {seed}"
        raise ArgumentError(flag, f"--object and --seed apply to the simulated cell only (the cell "
                                  f"{config.get('_path', cell)} is kind {config.get('kind')})")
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
    from vfgrasp_bt.app.recipe.paths import find_recipe
    from vfgrasp_bt.app.runner import RunOptions, run_recipe

    check_args(args)
    recipe = load_recipe(find_recipe(args.recipe, args.root), roots=args.root)
    config = cell_config_for(args.cell, recipe, args.object, args.seed)
    cell = make_cell(config)
    if "_object_from" in config and not args.quiet:
        print(f"placing {cell.config.get('object')} ({config['_object_from']})", file=sys.stderr)
    options = RunOptions(timeout_s=args.timeout_s, run_dir=args.run_dir, frames_every=args.frames_every,
                         image_format=args.image_format, quiet=args.quiet, live_port=args.live,
                         tree_view=args.tree)
    result = run_recipe(recipe, cell, options)
    report(result, args.quiet, args.json)
    return 0 if result.ok else 2
