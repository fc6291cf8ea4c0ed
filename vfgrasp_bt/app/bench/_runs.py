"""The simulated-cell benches' runs as cases on the executor (local worker processes or Ray).

A `BenchRun` names everything one run needs (recipe file, item, seed, cell, run folder), so it can
be sent to a worker; `run_bench` runs a list of them and returns the rows in case order, whatever
the number of workers. `--workers 1,2` runs the whole set once per worker count and says how long
each took and whether every row (wall times aside) came out the same.
"""

from __future__ import annotations

import argparse
import functools
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from vfgrasp_bt.app.executor import Progress, add_ray_option, cpu_seconds, default_workers, run_cases

if TYPE_CHECKING:
    from drivers.sim.catalogue import ObjectSpec

WALL_KEYS = ("wall_s",)


@dataclass(frozen=True)
class BenchRun:
    """One run of a bench: `recipe` (a file) on `item` (a catalogue name or an object spec)."""

    recipe: str
    item: str | ObjectSpec
    seed: int
    run_dir: str
    timeout_s: float
    hand_calibration: str | None = None
    cell: str = "sim"
    randomise: bool = False
    label: str = ""
    roots: tuple[str, ...] = ()  # --root folders the recipe's extends and include search


@functools.lru_cache(maxsize=16)
def _recipe(path: str, roots: tuple[str, ...]) -> Any:
    from vfgrasp_bt.app.recipe.loader import load_recipe

    return load_recipe(path, roots=roots)


def run_case(case: BenchRun) -> dict[str, Any]:
    """A worker's job: one run, its row (see `adaptive.run_one`)."""
    from vfgrasp_bt.app.bench.adaptive import run_one

    return run_one(_recipe(case.recipe, case.roots), case.item, case.seed, Path(case.run_dir), case.timeout_s,
                   Path(case.hand_calibration) if case.hand_calibration else None, case.cell, case.randomise)


def add_executor_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=_worker_counts, default=None, metavar="N[,N...]",
                   help=f"worker processes (default: the machine's cores, {default_workers()}); several, e.g. 1,2: "
                        "run the whole set once per count, print each wall time and check the rows agree")
    add_ray_option(p)


def _worker_counts(text: str) -> tuple[int, ...]:
    try:
        counts = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected whole numbers separated by commas, got {text!r}") from None
    if not counts or min(counts) < 1:
        raise argparse.ArgumentTypeError(f"worker counts must be at least 1, got {text!r}")
    return counts


@dataclass
class BenchTiming:
    """How long the set took with each worker count, and whether the rows agreed. `cpu_s`: the CPU time
    the runs used (None on Ray): over the wall time, the cores they had, which on a machine shared with
    other work can be fewer than the workers."""

    workers: list[int]
    wall_s: list[float]
    identical: bool
    cpu_s: list[float | None] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {"workers": self.workers, "wall_s": self.wall_s, "identical": self.identical, "cpu_s": self.cpu_s}

    def text(self) -> str:
        base = self.wall_s[0]
        cpu = self.cpu_s or [None] * len(self.wall_s)
        parts = [f"{w} worker{'s' if w > 1 else ''}: {s:.1f} s"
                 + (f" ({s / base:.2f} of {self.workers[0]})" if i and base > 0 else "")
                 + (f", {c / s:.1f} cores busy" if c is not None and s > 0 else "")
                 for i, (w, s, c) in enumerate(zip(self.workers, self.wall_s, cpu, strict=True))]
        agree = "identical" if self.identical else "DIFFERENT"
        return f"wall time {'; '.join(parts)}; per-run results (wall times aside) {agree}"


def strip_wall(row: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in row.items() if k not in WALL_KEYS}


def run_bench(cases: Sequence[BenchRun], args: argparse.Namespace,
              say: Callable[[BenchRun, dict[str, Any]], str]) -> tuple[list[dict[str, Any]], BenchTiming]:
    """Run `cases` as the options ask (`--workers`, `--ray`); `say(case, row)` is the progress note
    printed as each run ends. Returns the rows in case order and the timing."""
    counts = list(args.workers or (default_workers(),))
    if args.ray is not None:
        counts = counts[:1]
    results: list[list[dict[str, Any]]] = []
    walls: list[float] = []
    cpus: list[float | None] = []
    for k, n in enumerate(counts):
        # the last pass writes the run folders the caller reads; earlier ones keep theirs apart
        batch = list(cases) if k == len(counts) - 1 else [
            replace(c, run_dir=str(Path(c.run_dir).parent / f"w{n}-pass{k}" / Path(c.run_dir).name)) for c in cases]
        progress = Progress(len(batch), "runs")
        if len(counts) > 1:
            print(f"-- {n} worker{'s' if n > 1 else ''}", file=sys.stderr, flush=True)

        def done(i: int, row: dict[str, Any], batch: list[BenchRun] = batch, progress: Progress = progress) -> None:
            progress.step(say(batch[i], row))

        t0, c0 = time.perf_counter(), cpu_seconds()
        results.append(run_cases(run_case, batch, workers=n, ray=args.ray, on_result=done, ray_num_cpus=n))
        walls.append(round(time.perf_counter() - t0, 2))
        cpus.append(None if args.ray is not None else round(cpu_seconds() - c0, 2))
    first = [strip_wall(r) for r in results[0]]
    timing = BenchTiming(counts, walls, all([strip_wall(r) for r in rows] == first for rows in results[1:]), cpus)
    print(timing.text(), file=sys.stderr, flush=True)
    return results[-1], timing
