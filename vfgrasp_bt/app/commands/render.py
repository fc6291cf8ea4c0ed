"""`vfgrasp render RECIPE [--out tree.svg|png|dot|xml]`: the recipe's tree as unicode in the
terminal, or a Graphviz picture with the blackboard data flow (or BehaviorTree.CPP v4 XML)."""

from __future__ import annotations

import argparse
from pathlib import Path

from vfgrasp_bt.app.recipe.paths import add_root_option


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("render", help="draw a recipe's tree (terminal, svg, png, dot, BT.CPP xml)",
                       description="Draw a recipe's tree. Without --out: unicode in the terminal.")
    p.add_argument("recipe", metavar="RECIPE", help="recipe file or built-in recipe name")
    p.add_argument("--out", type=Path, help="write tree.svg, tree.png, tree.dot or tree.xml (Groot2)")
    p.add_argument("--no-blackboard", action="store_true", help="leave out the blackboard data flow")
    p.add_argument("--implicit-keys", action="store_true",
                   help="also draw the keys sense and perceive provide every tick (frame, device states, observations)")
    add_root_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from vfgrasp_bt.app.recipe import render
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import find_recipe

    recipe = load_recipe(find_recipe(args.recipe, args.root), roots=args.root)
    if args.out is None:
        print(render.text_tree(recipe), end="")
        return 0
    if args.out.suffix.lstrip(".").lower() not in render.FORMATS:
        print(f"error: cannot render '{args.out}': use .svg, .png, .dot or .xml")
        return 1
    out = render.write(recipe, args.out, blackboard=not args.no_blackboard, implicit=args.implicit_keys)
    print(f"wrote {out}")
    return 0
