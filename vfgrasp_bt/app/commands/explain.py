"""`vfgrasp explain RECIPE [--json]`: every effective parameter with the file:line that set it,
through extends and includes (and what each override replaced)."""

from __future__ import annotations

import argparse
import json
import sys

from vfgrasp_bt.app.recipe.paths import add_root_option


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("explain", help="every effective parameter and where it was set",
                       description="Show each effective value of a recipe with its origin file:line.")
    p.add_argument("recipe", metavar="RECIPE", help="recipe file or built-in recipe name")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    add_root_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from vfgrasp_bt.app.recipe import explain
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import find_recipe

    recipe = load_recipe(find_recipe(args.recipe, args.root), roots=args.root)
    if args.json:
        json.dump(explain.as_json(recipe), sys.stdout, indent=2, default=str)
        print()
    else:
        print(explain.as_text(recipe))
    return 0
