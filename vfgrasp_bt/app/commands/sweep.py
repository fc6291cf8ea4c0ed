"""`vfgrasp sweep SPEC.yaml [--out DIR] [--workers N | --ray ADDRESS] [--summary] [--plot F.png] [--json]`:
a study over recipe parameters, items, cells and seeds on the simulated cell (docs/sweeps.md).

Each case's row goes to stdout as it ends (and to DIR/results.jsonl and DIR/results.csv), the progress
line with its ETA to stderr. Run the same command again to resume a sweep that was stopped or killed:
the cases already in DIR/results.jsonl are skipped.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.executor import add_ray_option, default_workers


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="a study over recipe parameters, items and seeds (resumable)",
                       description="A study over recipe parameters, items, cells and seeds on the simulated "
                                   "cell, resumable: run the same command again to go on where it stopped "
                                   "(docs/sweeps.md).")
    p.add_argument("spec", type=Path, help="the sweep spec (YAML; docs/sweeps.md)")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="results folder (default sweeps/<the spec's sweep name>); the same folder again resumes")
    p.add_argument("--workers", type=_positive, default=None, metavar="N",
                   help=f"worker processes (default: the machine's cores, {default_workers()}); with --ray local, "
                        "the local instance's CPUs")
    add_ray_option(p, "run the cases")
    p.add_argument("--keep-runs", action="store_true", help="keep every case's run folder under DIR/runs/<case id>")
    p.add_argument("--summary", action="store_true", help="print success / damage / drop rates per parameter "
                                                          "value and per item at the end")
    p.add_argument("--plot", type=Path, metavar="FILE.png", help="draw those rates")
    p.add_argument("--json", action="store_true", help="print the rows and the summary as JSON at the end (no "
                                                       "row-by-row table)")
    p.set_defaults(func=run)


def _positive(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {n}")
    return n


def _cell(value: Any, width: int) -> str:
    if isinstance(value, float):
        text = f"{value:.4g}"
    elif value is None:
        text = "-"
    else:
        text = str(value)
    return f"{text:>{width}}"


def table_header(paths: list[str]) -> str:
    params = " ".join(f"{p:>{max(8, len(p))}}" for p in paths)
    return (f"{'case':8} {params} {'item':18} {'seed':>4} {'outcome':8} {'lift':>4} {'plac':>4} {'drop':>4} "
            f"{'dmg':>4} {'peak N':>7} {'ended by':>10} {'wall s':>6}")


def table_row(row: dict[str, Any], paths: list[str]) -> str:
    params = " ".join(_cell(row["params"].get(p), max(8, len(p))) for p in paths)
    flags = " ".join(f"{'-' if row.get(k) is None else ('yes' if row.get(k) else 'no'):>4}"
                     for k in ("lifted", "placed", "dropped", "damaged"))
    outcome = "carried" if row.get("success") else (row.get("outcome") or "?")[:8]
    return (f"{row['id'][:8]} {params} {str(row.get('item'))[:18]:18} {row.get('seed'):>4} {outcome:8} {flags} "
            f"{_cell(row.get('peak_pad_force_n'), 7)} {_cell(row.get('index'), 10)} {_cell(row.get('wall_s'), 6)}")


def run(args: argparse.Namespace) -> int:
    from vfgrasp_bt.app.executor import ExecutorError, Progress
    from vfgrasp_bt.app.sweep.cases import cases, columns
    from vfgrasp_bt.app.sweep.results import Results, run_sweep
    from vfgrasp_bt.app.sweep.spec import load_study
    from vfgrasp_bt.app.sweep.summary import plot_summary, summary, summary_text

    study = load_study(args.spec)
    out = args.out or Path("sweeps") / study.name
    results = Results(out, columns(study))
    all_cases = cases(study, out / "runs" if args.keep_runs else None)
    paths = [p.path for p in study.parameters]
    workers = args.workers or default_workers()
    progress = Progress(len(all_cases), "cases")

    def start(left: int, done: int) -> None:
        progress.done = progress.skipped = done
        where = f"on Ray ({args.ray})" if args.ray else f"on {workers} worker{'s' if workers > 1 else ''}"
        resumed = f"; {done} already in {results.jsonl}, resuming" if done else ""
        print(f"sweep {study.name}: {len(all_cases)} cases, {left} to run {where} -> {out}{resumed}", file=sys.stderr,
              flush=True)
        if not args.json:
            print(table_header(paths), flush=True)

    def row_done(case: Any, row: dict[str, Any], _count: int) -> None:
        if not args.json:
            print(table_row(row, paths), flush=True)
        progress.step(f"{case.item_label} seed {case.seed}: {row.get('outcome')}")

    try:
        done = run_sweep(all_cases, results, workers=workers, ray=args.ray, on_row=row_done, on_start=start)
    except ExecutorError as e:
        print(f"error: {e} (the rows written so far are kept: run the same command again to resume)",
              file=sys.stderr)
        return 2
    if done.foreign:
        print(f"note: {done.foreign} rows of {results.jsonl} belong to no case of this spec (another spec or "
              "recipe version wrote them): left out", file=sys.stderr)
    s = summary(study, done.rows)
    if args.json:
        doc = {"sweep": study.name, "description": study.description, "spec": str(study.spec),
               "recipe": str(study.recipe), "out": str(out), "resumed": done.resumed, "ran": done.ran,
               "rows": done.rows, "summary": s}
        json.dump(doc, sys.stdout, indent=2, default=str)
        print()
    elif args.summary:
        print()
        print(summary_text(s))
    if args.plot:
        print(f"plot: {plot_summary(s, args.plot, study.name)}", file=sys.stderr)
    print(f"{len(done.rows)} cases in {results.jsonl} and {results.csv} ({done.ran} run now, {done.resumed} "
          f"from before)", file=sys.stderr)
    return 0
