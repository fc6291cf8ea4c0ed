"""`vfgrasp bench recipes [--json] [--seeds N] [--recipes a,b]`: the product recipes (the paper's
six objects) on the simulated cell, N seeds each: per run the outcome by ground truth, the IfG
index that ended the squeeze (the last one, after any regrasp) with its value and threshold, the
peak pad force against the item's damage limit, regrasps and tightenings, and the wall time.

With --objects-dir DIR or --family NAME every recipe runs on each of those items instead of its own
(products nobody tuned the recipe on). Every run is domain-randomised per seed unless --no-randomise;
the limit is then the drawn one, the one ground truth judged with.

Success = the run succeeded and by ground truth the item was lifted, placed, not dropped and not
damaged. Progress goes to stderr, the table (or JSON) to stdout. Exit 0 when every recipe carries
its item(s) with the default seed (seed 0), 2 when not.
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.bench._args import add_item_options, chosen_items, seed_range, sim_bench_parser
from vfgrasp_bt.app.bench._runs import BenchRun, add_executor_options, run_bench
from vfgrasp_bt.app.bench.adaptive import item_name

PRODUCTS = ("toy_cake", "toy_cupcake", "sausage", "potato_chip", "cream_puff", "hamburger_steak")


def _progress_note(case: BenchRun, run: dict[str, Any]) -> str:
    return (f"{case.label}: {'ok' if run['success'] else 'FAIL'} ({run['outcome']}"
            f"{': ' + run['reason'] if run['reason'] else ''}) {run['wall_s']} s")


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


def damage_limit_n(item: Any) -> float:
    """The pad force limit of an item (a catalogue name or a spec) as its file gives it."""
    from drivers.sim.catalogue import load_object

    spec = load_object(item) if isinstance(item, str) else item
    return spec.damage.max_pad_force_n


def recipe_row(recipe: str, item: Any, seed: int, run: dict[str, Any], run_dir: Path) -> dict[str, Any]:
    """One row of the table: the run's outcome, its peak pad force against the limit ground truth
    judged with (the drawn one when randomised), the squeeze's decision, and what ground truth saw
    (lifted, placed, dropped, damaged and how)."""
    peak = run.get("peak_pad_force_n")
    peak_n = max(peak.values()) if isinstance(peak, dict) and peak else peak
    drawn = run.get("randomised")
    limit = drawn["max_pad_force_n"]["drawn"] if drawn else damage_limit_n(item)
    row = {"recipe": recipe, "object": item_name(item), "seed": seed, "success": run["success"],
           "outcome": run["outcome"], "reason": run["reason"], "peak_pad_force_n": peak_n,
           "limit_n": limit, "wall_s": run["wall_s"], **run_details(run_dir),
           **{k: run.get(k) for k in ("lifted", "placed", "dropped", "damaged", "damage")}}
    if drawn:
        row["randomised"] = drawn
    return row


def main(argv: list[str] | None = None) -> int:
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import add_root_option, find_recipe

    p = sim_bench_parser("recipes", __doc__, seeds=1, timeout_s=60.0, what="recipe (1: the default seed 0)")
    p.add_argument("--recipes", help=f"comma-separated product recipes, names on the search path (default: "
                                     f"{','.join(PRODUCTS)})")
    add_root_option(p)
    add_item_options(p)
    add_executor_options(p)
    args = p.parse_args(argv)
    names = args.recipes.split(",") if args.recipes else list(PRODUCTS)
    chosen = chosen_items(p, args)
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        cases = []
        for name in names:
            path = str(find_recipe(name, args.root))
            recipe = load_recipe(path, roots=args.root)
            items = chosen if chosen is not None else [(recipe.object or {}).get("sim") or name]
            for item in items:
                obj = item_name(item)
                for seed in seed_range(args):
                    run_dir = root / (f"{name}-{seed}" if chosen is None else f"{name}-{obj}-{seed}")
                    label = f"{name} {'' if chosen is None else obj + ' '}seed {seed}"
                    cases.append(BenchRun(path, item, seed, str(run_dir), args.timeout_s, randomise=args.randomise,
                                          label=label, roots=tuple(args.root)))
        runs, timing = run_bench(cases, args, _progress_note)
        rows = [recipe_row(Path(c.recipe).stem, c.item, c.seed, run, Path(c.run_dir)) for c, run in zip(cases, runs,
                                                                                                        strict=True)]
    if args.json:
        json.dump({"runs": rows, "executor": timing.as_dict()}, sys.stdout, indent=2, default=str)
        print()
    else:
        width = max([16, *(len(r["object"]) for r in rows)]) if chosen is not None else 0
        obj_head = f"{'object':{width}} " if width else ""
        print(f"{'recipe':16} {obj_head}{'seed':>4} {'outcome':8} {'ended by':16} {'peak N / limit':>15} {'regr':>4} "
              f"{'tight':>5} {'wall s':>6}")
        for r in rows:
            ended = (f"{r['index']} {r['index_value']:.3g}/{r['threshold']:g}" if r.get("index") else "-")
            peak = f"{r['peak_pad_force_n']:.2f} / {r['limit_n']:.3g}" if r["peak_pad_force_n"] is not None else "-"
            obj = f"{r['object']:{width}} " if width else ""
            print(f"{r['recipe']:16} {obj}{r['seed']:>4} {'carried' if r['success'] else 'FAILED':8} {ended:16} "
                  f"{peak:>15} {r.get('regrasps', 0):>4} {r.get('tightens', 0):>5} {r['wall_s']:>6}")
            if not r["success"]:
                print(f"{'':16}      {r['reason'] or 'ground truth: not carried'}")
        ok = sum(r["success"] for r in rows)
        print(f"carried {ok}/{len(rows)}")
    defaults = [r for r in rows if r["seed"] == 0]
    return 0 if defaults and all(r["success"] for r in defaults) else 2
