"""Command-line options the simulated-cell benches share."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from vfgrasp_bt.app.argtypes import non_negative_int, positive_int

if TYPE_CHECKING:
    from drivers.sim.catalogue import ObjectSpec

DEFAULT_FAMILY_COUNT = 5


class BenchParser(argparse.ArgumentParser):
    """Usage mistakes are the user's: the usage, one line saying what is wrong, exit 1 (as `vfgrasp`)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(1, f"{self.prog}: error: {message}\n")


def sim_bench_parser(name: str, doc: str, seeds: int, timeout_s: float, what: str = "object",
                     keep_help: str = "keep the run folders here (default: a temporary folder)"
                     ) -> argparse.ArgumentParser:
    """A parser with --json, --seeds (per `what`), --first-seed, --timeout-s and --keep."""
    p = BenchParser(prog=f"vfgrasp bench {name}", description=doc.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--seeds", type=positive_int, default=seeds, help=f"seeds per {what} (default {seeds})")
    p.add_argument("--first-seed", type=non_negative_int, default=0,
                   help="the first seed (default 0): parameters are chosen on seeds below 1000, so e.g. 1000 with "
                        "--seeds 10 runs seeds 1000-1009, placements no recipe parameter was chosen on")
    p.add_argument("--timeout-s", type=float, default=timeout_s,
                   help=f"cell-time limit per run (default {timeout_s:g} s)")
    p.add_argument("--keep", type=Path, help=keep_help)
    return p



def seed_range(args: argparse.Namespace) -> range:
    """The seeds --first-seed and --seeds name."""
    return range(args.first_seed, args.first_seed + args.seeds)


def add_catalogue_options(p: argparse.ArgumentParser, cell: str, cell_help: str, recipe: str) -> None:
    """--objects, --cell, --recipe and --root for a bench that runs one recipe over catalogue objects."""
    from vfgrasp_bt.app.recipe.paths import add_root_option

    p.add_argument("--objects", help="comma-separated catalogue names (default: all)")
    p.add_argument("--cell", default=cell, help=f"simulated cell config (default {cell}{cell_help})")
    p.add_argument("--recipe", help=f"the recipe to run, a file or a name on the search path (default trees/{recipe})")
    add_root_option(p)


def catalogue_names(args: argparse.Namespace) -> list[str]:
    """The --objects list, or every object of the simulated catalogue (sorted)."""
    from drivers.sim.catalogue import object_names

    return args.objects.split(",") if args.objects else sorted(object_names())


def add_item_options(p: argparse.ArgumentParser) -> None:
    """--objects-dir, --family (with --count, --family-seed) and --randomise / --no-randomise: items from
    outside the package, and domain randomisation per seed."""
    p.add_argument("--objects-dir", type=Path, metavar="DIR",
                   help="every object YAML file in DIR (e.g. written by `vfgrasp sim generate`)")
    p.add_argument("--family", metavar="NAME",
                   help="items drawn on the fly from a product family (`vfgrasp sim families`), or 'all'")
    p.add_argument("--count", type=positive_int, metavar="N",
                   help=f"items per family with --family (default {DEFAULT_FAMILY_COUNT})")
    p.add_argument("--family-seed", type=non_negative_int, default=None, metavar="S",
                   help="the seed the family's items are drawn with (default: --first-seed, so that held-out "
                        "placements, e.g. --first-seed 1000, also draw items no parameter was chosen on)")
    p.add_argument("--randomise", action=argparse.BooleanOptionalAction, default=True,
                   help="domain randomisation per seed: mass, friction, size, modulus, damage limits, colours, "
                        "lighting, camera noise (default: on; --no-randomise: the object files' own values)")


def chosen_items(p: argparse.ArgumentParser, args: argparse.Namespace) -> list[ObjectSpec] | None:
    """The items --objects-dir or --family name (None: neither, the bench's own choice). A usage
    mistake ends through `p.error`; a wrong family or object file raises ObjectFileError."""
    from drivers.sim.catalogue import load_directory

    given = [opt for opt, value in (("--objects", getattr(args, "objects", None)), ("--objects-dir", args.objects_dir),
                                    ("--family", args.family)) if value]
    if len(given) > 1:
        p.error(f"choose one of {', '.join(given)}")
    if args.count is not None and not args.family:
        p.error("--count needs --family")
    if args.objects_dir is not None:
        return load_directory(args.objects_dir)
    if args.family:
        seed = args.first_seed if args.family_seed is None else args.family_seed
        return family_items(args.family, args.count or DEFAULT_FAMILY_COUNT, seed)
    return None


def family_items(name: str, count: int, seed: int) -> list[ObjectSpec]:
    """`count` items of the family `name` ('all': of every family) drawn with `seed`."""
    from drivers.sim.family import family_names, load_family
    from drivers.sim.generate import generate
    from vfgrasp_bt.core.errors import Location, ObjectFileError, Problem

    names = family_names() if name == "all" else [name]
    items: list[ObjectSpec] = []
    for n in names:
        try:
            family = load_family(n)
        except ObjectFileError as e:
            first = e.problems[0]
            if len(e.problems) == 1 and first.location.file == n and not first.location.line:
                raise ObjectFileError(Problem(Location(f"--family {n}:"), first.message, key="family")) from None
            raise
        items += [item.spec for item in generate(family, count, seed)]
    return items
