"""`vfgrasp runs [ROOT]`: the recorded runs as a table (outcome, reason, object, times), newest
first, filterable; `--html` (re)writes each run's report.html. The run folders are the store."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("runs", help="list recorded runs (outcome, reason, object, times)",
                       description="List the run folders under ROOT (default runs/), newest first.")
    p.add_argument("root", nargs="?", type=Path, default=Path("runs"), help="folder holding run folders")
    p.add_argument("--recipe", help="only runs of this recipe")
    p.add_argument("--outcome", help="only runs with this outcome (success, failure, device_error, ...)")
    p.add_argument("--last", type=int, default=0, help="only the newest N")
    p.add_argument("--html", action="store_true", help="(re)write report.html in each listed run folder")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.set_defaults(func=run)


def load_runs(root: Path) -> list[tuple[Path, dict[str, Any]]]:
    rows = []
    for summary in sorted(root.glob("*/summary.json")):
        try:
            rows.append((summary.parent, json.loads(summary.read_text(encoding="utf-8"))))
        except (OSError, json.JSONDecodeError) as e:
            print(f"warning: {summary}: unreadable ({e})", file=sys.stderr)
    rows.sort(key=lambda r: r[1].get("closed_at_unix_s", 0.0), reverse=True)
    return rows


def _object(s: dict[str, Any]) -> str:
    truth = s.get("ground_truth") or {}
    return str(truth.get("object") or (s.get("object") or {}).get("sim") or "")


def run(args: argparse.Namespace) -> int:
    from vfgrasp_bt.core.errors import FileProblem

    if not args.root.is_dir():
        raise FileProblem.at(str(args.root), "no such folder of runs")
    rows = [(d, s) for d, s in load_runs(args.root)
            if (not args.recipe or s.get("recipe") == args.recipe)
            and (not args.outcome or s.get("outcome") == args.outcome)]
    if args.last:
        rows = rows[:args.last]
    if args.html:
        from vfgrasp_bt.app.report_html import write_html

        for d, s in rows:
            write_html(d, s)
    table = [{"run": d.name, "recipe": s.get("recipe"), "cell": s.get("cell"), "object": _object(s),
              "outcome": s.get("outcome"), "reason": s.get("failure_reason") or "",
              "cell_time_s": s.get("cell_time_s"), "wall_time_s": s.get("wall_time_s")} for d, s in rows]
    if args.json:
        json.dump(table, sys.stdout, indent=2)
        print()
        return 0
    if not table:
        print(f"no runs under {args.root}")
        return 0
    print(f"{'run':34} {'recipe':18} {'object':16} {'outcome':12} {'cell s':>7} {'wall s':>7}  reason")
    for r in table:
        print(f"{r['run'][:34]:34} {str(r['recipe'])[:18]:18} {r['object'][:16]:16} {r['outcome']!s:12} "
              f"{r['cell_time_s'] or 0:7.2f} {r['wall_time_s'] or 0:7.2f}  {r['reason'][:60]}")
    return 0
