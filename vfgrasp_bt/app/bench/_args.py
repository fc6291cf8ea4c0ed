"""Command-line options the simulated-cell benches share."""

from __future__ import annotations

import argparse
from pathlib import Path


def sim_bench_parser(name: str, doc: str, seeds: int, timeout_s: float, what: str = "object",
                     keep_help: str = "keep the run folders here (default: a temporary folder)"
                     ) -> argparse.ArgumentParser:
    """A parser with --json, --seeds (per `what`), --first-seed, --timeout-s and --keep."""
    p = argparse.ArgumentParser(prog=f"vfgrasp bench {name}", description=doc.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--seeds", type=_positive, default=seeds, help=f"seeds per {what} (default {seeds})")
    p.add_argument("--first-seed", type=_non_negative, default=0,
                   help="the first seed (default 0): e.g. 10 with --seeds 10 runs seeds 10-19, placements "
                        "no recipe parameter was chosen on")
    p.add_argument("--timeout-s", type=float, default=timeout_s,
                   help=f"cell-time limit per run (default {timeout_s:g} s)")
    p.add_argument("--keep", type=Path, help=keep_help)
    return p


def _count(text: str, least: int) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < least:
        raise argparse.ArgumentTypeError(f"expected a whole number >= {least}, got {n}")
    return n


def _positive(text: str) -> int:
    return _count(text, 1)


def _non_negative(text: str) -> int:
    return _count(text, 0)


def seed_range(args: argparse.Namespace) -> range:
    """The seeds --first-seed and --seeds name."""
    return range(args.first_seed, args.first_seed + args.seeds)


def add_catalogue_options(p: argparse.ArgumentParser, cell: str, cell_help: str, recipe: str) -> None:
    """--objects, --cell and --recipe for a bench that runs one recipe over catalogue objects."""
    p.add_argument("--objects", help="comma-separated catalogue names (default: all)")
    p.add_argument("--cell", default=cell, help=f"simulated cell config (default {cell}{cell_help})")
    p.add_argument("--recipe", type=Path, help=f"the recipe to run (default trees/{recipe})")


def catalogue_names(args: argparse.Namespace) -> list[str]:
    """The --objects list, or every object of the simulated catalogue (sorted)."""
    from drivers.sim.catalogue import object_names

    return args.objects.split(",") if args.objects else sorted(object_names())
