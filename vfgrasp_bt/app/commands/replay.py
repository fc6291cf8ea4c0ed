"""`vfgrasp replay RUN_DIR [--recipe FILE]`: run a recipe (by default the run's own resolved
recipe) against a recorded run's frames and driver states, and compare the decisions."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.recipe.paths import add_root_option


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="replay a recorded run through a (changed) recipe",
                       description="Play a run folder's log.mcap back as a cell and run a recipe on it: the "
                                   "perception and every decision are recomputed from the recorded frames.")
    p.add_argument("run", type=Path, help="a run folder (holds log.mcap and recipe.resolved.yaml)")
    p.add_argument("--recipe", help="recipe to run instead of the recorded one")
    add_root_option(p)
    p.add_argument("--run-dir", type=Path, help="folder for the replay's own record (default runs/<time>-replay-...)")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--json", action="store_true", help="print the comparison as JSON")
    p.set_defaults(func=run)


def decisions(summary: dict[str, Any]) -> list[tuple[float, str, str, str]]:
    return [(round(float(e["time_s"]), 3), e["stage"], e["kind"], e.get("message", ""))
            for e in summary.get("decisions", []) + summary.get("failures", [])
            if isinstance(e, dict) and {"time_s", "stage", "kind"} <= e.keys()]


def run(args: argparse.Namespace) -> int:
    from drivers import make_cell
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import find_recipe
    from vfgrasp_bt.app.runner import RunOptions, run_recipe
    from vfgrasp_bt.core.errors import FileProblem

    original_summary = args.run / "summary.json"
    if not original_summary.is_file():
        raise FileProblem.at(str(args.run), "not a run folder (no summary.json)")
    try:
        before = json.loads(original_summary.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise FileProblem.at(str(original_summary), f"not a readable run summary ({e})") from None
    if not isinstance(before, dict) or not isinstance(before.get("decisions", []), list) \
            or not isinstance(before.get("failures", []), list):
        raise FileProblem.at(str(original_summary), "not a run summary (expected a JSON object with decisions)")
    recipe_path = find_recipe(args.recipe, args.root) if args.recipe else args.run / "recipe.resolved.yaml"
    recipe = load_recipe(recipe_path, roots=args.root)
    cell = make_cell({"kind": "replay", "run": str(args.run), "_path": str(args.run)})
    result = run_recipe(recipe, cell, RunOptions(run_dir=args.run_dir, quiet=args.quiet, frames_every=0,
                                                 runs_root=Path("runs")))
    report = {"original": {"outcome": before.get("outcome"), "decisions": decisions(before)},
              "replay": {"outcome": result.outcome, "decisions": decisions(result.summary),
                         "run_dir": str(result.run_dir)}}
    if args.json:
        json.dump(report, sys.stdout, indent=2)
        print()
    else:
        for side in ("original", "replay"):
            print(f"{side}: {report[side]['outcome']}")
            for t, stage, kind, msg in report[side]["decisions"]:
                print(f"  {t:8.3f} s  {stage}: {kind} {msg}")
    return 0 if result.ok else 2
