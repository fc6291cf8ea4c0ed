"""`vfgrasp bench NAME [ARGS]`: run a benchmark from `vfgrasp_bt/bench/NAME.py`."""

from __future__ import annotations

import argparse
import importlib
import pkgutil

from vfgrasp_bt.app import bench


def available() -> list[str]:
    return sorted(i.name for i in pkgutil.iter_modules(bench.__path__) if not i.name.startswith("_"))


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="run a benchmark (perception, sim, ...)",
                       description="Benchmarks: " + ", ".join(available()))
    p.add_argument("name", choices=available())
    p.add_argument("rest", nargs=argparse.REMAINDER, help="arguments for the benchmark (--json, ...)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    module = importlib.import_module(f"vfgrasp_bt.app.bench.{args.name}")
    return int(module.main(args.rest) or 0)
