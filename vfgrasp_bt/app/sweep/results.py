"""A sweep's output folder and its resume: rows are appended to `results.jsonl` as cases end (flushed
and synced, so a kill loses at most the row being written) and to `results.csv`; a sweep started again
on the folder runs only the cases whose id is not there yet. A torn last line, the write a kill
interrupted, is cut off first, so no case is lost or repeated.
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.sweep.cases import SweepCase, flat, run_case
from vfgrasp_bt.core.errors import FileProblem

RESULTS, TABLE = "results.jsonl", "results.csv"


class ResultsFileError(FileProblem):
    """A sweep's results file cannot be resumed from."""


def read_results(path: Path) -> list[dict[str, Any]]:
    """The rows of a results file. A torn last line (the write a kill interrupted) is cut off the file,
    so that appending goes on after the last whole row; a broken line before the last is an error."""
    if not path.exists():
        return []
    data = path.read_bytes()
    lines = data.split(b"\n")  # every part but the last was followed by a newline
    rows: list[dict[str, Any]] = []
    keep = pos = 0
    for n, line in enumerate(lines, 1):
        ended = n < len(lines)
        pos += len(line) + ended
        if line.strip():
            try:
                row = json.loads(line)
                if not isinstance(row, dict) or "id" not in row:
                    raise ValueError("not a row")
            except ValueError:
                if any(x.strip() for x in lines[n:]):
                    raise ResultsFileError.at(str(path), "not a JSON row with an 'id' (not a sweep's results, or "
                                                         "edited): move the file away to start afresh", n, 1) from None
                break
            rows.append(row)
            if not ended:  # a whole row, its newline not yet written
                with path.open("ab") as f:
                    f.write(b"\n")
                return rows
        keep = pos
    if keep < len(data):
        with path.open("r+b") as f:
            f.truncate(keep)
    return rows


@dataclass
class Results:
    """A sweep's output folder: rows appended to results.jsonl (flushed and synced per case) and
    results.csv (rewritten in case order when the sweep ends)."""

    out: Path
    columns: tuple[str, ...]

    def __post_init__(self) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        self.jsonl = self.out / RESULTS
        self.csv = self.out / TABLE

    def existing(self) -> list[dict[str, Any]]:
        return read_results(self.jsonl)

    def append(self, row: dict[str, Any]) -> None:
        with self.jsonl.open("a", encoding="utf-8") as f:
            f.write(json.dumps(row, default=str) + "\n")
            f.flush()
            os.fsync(f.fileno())
        new = not self.csv.exists()
        with self.csv.open("a", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, self.columns, extrasaction="ignore")
            if new:
                w.writeheader()
            w.writerow(_cells_text(flat(row)))

    def write_table(self, rows: Iterable[dict[str, Any]]) -> None:
        tmp = self.csv.with_suffix(".csv.tmp")
        with tmp.open("w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, self.columns, extrasaction="ignore")
            w.writeheader()
            for row in rows:
                w.writerow(_cells_text(flat(row)))
        tmp.replace(self.csv)


def _cells_text(row: Mapping[str, Any]) -> dict[str, Any]:
    return {k: json.dumps(v, default=str) if isinstance(v, (dict, list)) else v for k, v in row.items()}


@dataclass
class SweepRun:
    """What a sweep did: every row of its cases in case order, how many were already done and rows of
    the folder that belong to no case of this study (another spec or recipe wrote them)."""

    rows: list[dict[str, Any]]
    resumed: int
    ran: int
    foreign: int


def run_sweep(all_cases: Sequence[SweepCase], results: Results, *, workers: int = 1, ray: str | None = None,
              fn: Callable[[SweepCase], dict[str, Any]] | None = None,
              on_row: Callable[[SweepCase, dict[str, Any], int], None] | None = None,
              on_start: Callable[[int, int], None] | None = None) -> SweepRun:
    """Run the cases whose id is not yet in `results` with `fn` (default `run_case`), appending each row as
    it ends; `on_start(todo, done)` before the first, `on_row(case, row, k)` after each (k: rows so far)."""
    from vfgrasp_bt.app.executor import run_cases

    ids = {c.id for c in all_cases}
    done: dict[str, dict[str, Any]] = {}
    foreign = 0
    for row in results.existing():
        if row["id"] in ids:
            done.setdefault(row["id"], row)
        else:
            foreign += 1
    todo = [c for c in all_cases if c.id not in done]
    results.write_table(done[c.id] for c in all_cases if c.id in done)
    if on_start is not None:
        on_start(len(todo), len(done))
    count = len(done)

    def finished(i: int, row: dict[str, Any]) -> None:
        nonlocal count
        if row.get("outcome") == "interrupted":  # stopped by Ctrl-C or a signal: not a result, run it again
            return
        row = {"id": todo[i].id, **{k: v for k, v in row.items() if k != "id"}}
        results.append(row)
        done[todo[i].id] = row
        count += 1
        if on_row is not None:
            on_row(todo[i], row, count)

    run_cases(fn or run_case, todo, workers=workers, ray=ray, on_result=finished, ray_num_cpus=workers)
    rows = [done[c.id] for c in all_cases if c.id in done]
    results.write_table(rows)
    return SweepRun(rows, len(all_cases) - len(todo), len(todo), foreign)
