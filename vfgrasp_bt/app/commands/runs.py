"""`vfgrasp runs [ROOT]`: the recorded runs as a table (outcome, reason, object, times), newest
first, filterable; `--html` (re)writes each run's report.html. The run folders are the store.

A folder whose run never finished is listed as `incomplete`: it has no summary, or its summary
still says "running" while the process that wrote it (same host, same pid) is gone; one whose
summary cannot be read (broken JSON, not an object) as `unreadable`."""

from __future__ import annotations

import argparse
import json
import os
import socket
import sys
from pathlib import Path
from typing import Any

RUN_FILES = ("summary.json", "log.mcap", "events.jsonl")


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


def _alive(s: dict[str, Any]) -> bool:
    """Whether the process that wrote a "running" summary still runs (only known on its host)."""
    host, pid = s.get("host"), s.get("pid")
    if isinstance(host, str) and host != socket.gethostname():
        return True  # another machine's run: it cannot be checked from here
    if not isinstance(pid, int) or isinstance(pid, bool):
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def read_run(d: Path) -> dict[str, Any]:
    """A run folder's summary, or a stand-in saying why there is none (`incomplete`, `unreadable`)."""
    path = d / "summary.json"
    mtime = max((d / n).stat().st_mtime for n in RUN_FILES if (d / n).exists())
    if not path.exists():
        return {"outcome": "incomplete", "failure_reason": "no summary.json (the run stopped before writing one)",
                "closed_at_unix_s": mtime}
    try:
        s = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        return {"outcome": "unreadable", "failure_reason": f"summary.json: {e}", "closed_at_unix_s": mtime}
    if not isinstance(s, dict):
        return {"outcome": "unreadable", "failure_reason": f"summary.json holds a {type(s).__name__}, not a summary",
                "closed_at_unix_s": mtime}
    if s.get("outcome") == "running" and not _alive(s):
        s = {**s, "outcome": "incomplete", "closed_at_unix_s": mtime,
             "failure_reason": f"the process ended after {s.get('cell_time_s', 0)} s of cell time, before the "
                               f"run finished"}
    return s


def _when(s: dict[str, Any]) -> float:
    for k in ("closed_at_unix_s", "started_at_unix_s"):
        v = s.get(k)
        if isinstance(v, (int, float)):
            return float(v)
    return 0.0


def load_runs(root: Path) -> list[tuple[Path, dict[str, Any]]]:
    rows = [(d, read_run(d)) for d in sorted(root.iterdir())
            if d.is_dir() and any((d / n).exists() for n in RUN_FILES)]
    rows.sort(key=lambda r: _when(r[1]), reverse=True)
    return rows


def _number(v: Any) -> float:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else 0.0


def _object(s: dict[str, Any]) -> str:
    truth = s.get("ground_truth") if isinstance(s.get("ground_truth"), dict) else {}
    obj = s.get("object") if isinstance(s.get("object"), dict) else {}
    return str(truth.get("object") or obj.get("sim") or "")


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
            if s.get("outcome") not in ("incomplete", "unreadable"):
                write_html(d, s)
    table = [{"run": d.name, "recipe": s.get("recipe"), "cell": s.get("cell"), "object": _object(s),
              "outcome": s.get("outcome"), "reason": str(s.get("failure_reason") or ""),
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
              f"{_number(r['cell_time_s']):7.2f} {_number(r['wall_time_s']):7.2f}  {r['reason'][:60]}")
    return 0
