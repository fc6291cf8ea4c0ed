"""`vfgrasp bench recipes [--json] [--seeds N] [--recipes a,b]`: the product recipes (the paper's
six objects) on the simulated cell, N seeds each: per run the outcome by ground truth, the IfG
index that ended the squeeze (the last one, after any regrasp) with its value and threshold, the
peak pad force against the item's damage limit, regrasps and tightenings, and the wall time.

Success = the run succeeded and by ground truth the item was lifted, placed, not dropped and not
damaged. Progress goes to stderr, the table (or JSON) to stdout. Exit 0 when every recipe carries
its item with the default seed (seed 0), 2 when not.
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.bench._args import seed_range, sim_bench_parser
from vfgrasp_bt.app.bench.adaptive import run_one

PRODUCTS = ("toy_cake", "toy_cupcake", "sausage", "potato_chip", "cream_puff", "hamburger_steak")


def run_details(run_dir: Path) -> dict[str, Any]:
    """What the summary in a run folder says about the squeeze's decision and the reactions."""
    try:
        summary = json.loads((run_dir / "summary.json").read_text())
    except (OSError, ValueError):
        return {}
    decisions = summary.get("decisions", [])
    fired = next((e["values"] for e in reversed(decisions) if e["kind"] == "grasp_complete"), {})
    return {"index": fired.get("index"), "index_value": fired.get("value"), "threshold": fired.get("threshold"),
            "regrasps": sum(e["kind"] == "regrasp" for e in decisions),
            "tightens": sum(e["kind"] == "tighten" for e in decisions)}


def damage_limit_n(object_name: str) -> float:
    from drivers.sim.catalogue import load_object

    return load_object(object_name).damage.max_pad_force_n


def main(argv: list[str] | None = None) -> int:
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import trees_root

    p = sim_bench_parser("recipes", __doc__, seeds=1, timeout_s=60.0, what="recipe (1: the default seed 0)")
    p.add_argument("--recipes", help=f"comma-separated product recipes (default: {','.join(PRODUCTS)})")
    args = p.parse_args(argv)
    names = args.recipes.split(",") if args.recipes else list(PRODUCTS)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        for name in names:
            recipe = load_recipe(trees_root() / f"{name}.yaml")
            item = (recipe.object or {}).get("sim") or name
            limit = damage_limit_n(item)
            for seed in seed_range(args):
                run_dir = root / f"{name}-{seed}"
                run = run_one(recipe, item, seed, run_dir, args.timeout_s)
                peak = run.get("peak_pad_force_n")
                peak_n = max(peak.values()) if isinstance(peak, dict) and peak else peak
                row = {"recipe": name, "object": item, "seed": seed, "success": run["success"],
                       "outcome": run["outcome"], "reason": run["reason"], "peak_pad_force_n": peak_n,
                       "limit_n": limit, "wall_s": run["wall_s"], **run_details(run_dir)}
                rows.append(row)
                print(f"{name} seed {seed}: {'ok' if row['success'] else 'FAIL'} ({row['outcome']}"
                      f"{': ' + row['reason'] if row['reason'] else ''}) {row['wall_s']} s",
                      file=sys.stderr, flush=True)
    if args.json:
        json.dump({"runs": rows}, sys.stdout, indent=2, default=str)
        print()
    else:
        print(f"{'recipe':16} {'seed':>4} {'outcome':8} {'ended by':16} {'peak N / limit':>15} {'regr':>4} "
              f"{'tight':>5} {'wall s':>6}")
        for r in rows:
            ended = (f"{r['index']} {r['index_value']:.3g}/{r['threshold']:g}" if r.get("index") else "-")
            peak = f"{r['peak_pad_force_n']:.2f} / {r['limit_n']:g}" if r["peak_pad_force_n"] is not None else "-"
            print(f"{r['recipe']:16} {r['seed']:>4} {'carried' if r['success'] else 'FAILED':8} {ended:16} "
                  f"{peak:>15} {r.get('regrasps', 0):>4} {r.get('tightens', 0):>5} {r['wall_s']:>6}")
            if not r["success"]:
                print(f"{'':16}      {r['reason'] or 'ground truth: not carried'}")
        ok = sum(r["success"] for r in rows)
        print(f"carried {ok}/{len(rows)}")
    defaults = [r for r in rows if r["seed"] == 0]
    return 0 if defaults and all(r["success"] for r in defaults) else 2
