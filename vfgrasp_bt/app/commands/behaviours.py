"""`vfgrasp behaviours [--markdown] [--json]`: the reference of every behaviour and control node,
generated from their declarations (parameters with type, default, unit, range, doc; keys read
and written; devices used)."""

from __future__ import annotations

import argparse
import json
import sys


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("behaviours", help="the behaviour reference (from the declarations)",
                       description="Print every behaviour a recipe can use, with its parameters.")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--markdown", action="store_true", help="Markdown tables")
    fmt.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from behaviours.registry import default_registry
    from vfgrasp_bt.app.recipe import reference

    reg = default_registry()
    ref = reference.reference(reg)
    for problem in getattr(reg, "problems", []):
        print(f"warning: {problem}", file=sys.stderr)
    if args.json:
        json.dump(ref, sys.stdout, indent=2)
        print()
    elif args.markdown:
        print(reference.as_markdown(ref), end="")
    else:
        print(reference.as_text(ref), end="")
    return 0
