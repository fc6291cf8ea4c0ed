"""`vfgrasp bench stiffness [--json] [--seeds N] [--objects a,b] [--plot F.png]`: the stiffness probe
(`trees/stiffness_probe.yaml`: prepare, the exploratory squeeze, release) on catalogue objects of
the simulated cell, N seeds each, against the catalogue's Young's moduli.

Per object: probes classified / run, the median stiffness (N/mm) and effective modulus (Pa), their
spread across seeds (max/min - 1; the acceptance asks <= 15 %), the classes and why probes were
refused. Then the ranking: every pair of objects whose catalogue moduli differ (a rigid item has no
modulus: it ranks above every soft one) must be estimated in the same order; a "hard" estimate is a
lower bound and ranks above any smaller estimate. Exit 0 when the ranking and the repeatability
hold, 2 when not. Progress goes to stderr, the table (or JSON) to stdout.
"""

from __future__ import annotations

import json
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.bench._args import add_catalogue_options, catalogue_names, seed_range, sim_bench_parser
from vfgrasp_bt.app.bench._runs import BenchRun, add_executor_options, run_bench
from vfgrasp_bt.app.bench.adaptive import calibrate_hand, spread

MAX_SPREAD = 0.15


def probe_result(run_dir: Path) -> dict[str, Any]:
    """The probe's last result in a run folder: the stiffness event's values, or the refusal."""
    try:
        summary = json.loads((run_dir / "summary.json").read_text())
    except (OSError, ValueError):
        return {}
    for e in reversed(summary.get("decisions", [])):
        if e["kind"] == "stiffness":
            return dict(e["values"])
        if e["kind"] == "stiffness_refused":
            return {"refused": e["message"]}
    return {}


def true_moduli(names: list[str]) -> dict[str, float]:
    """The catalogue's Young's modulus per object; rigid items (no modulus) are infinitely stiff."""
    from drivers.sim.catalogue import load_object

    out = {}
    for name in names:
        young = load_object(name).young_pa
        out[name] = math.inf if young is None else float(young)
    return out


def summarise(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for name in dict.fromkeys(r["object"] for r in rows):
        mine = [r for r in rows if r["object"] == name]
        done = [r for r in mine if r.get("modulus_pa")]
        es = sorted(r["modulus_pa"] for r in done)
        ks = sorted(r["stiffness_n_per_mm"] for r in done)
        out.append({"object": name, "runs": len(mine), "classified": len(done),
                    "true_modulus_pa": mine[0]["true_modulus_pa"],
                    "stiffness_n_per_mm": ks[len(ks) // 2] if ks else None,
                    "modulus_pa": es[len(es) // 2] if es else None,
                    "bound": bool(done) and sum(bool(r.get("bound")) for r in done) * 2 > len(done),
                    "modulus_spread": spread(es),
                    "classes": sorted({str(r.get("klass")) for r in done}),
                    "refused": sorted({str(r["refused"]) for r in mine if r.get("refused")})})
    return out


def ranking(table: list[dict[str, Any]]) -> dict[str, Any]:
    """Pairs of objects with different catalogue moduli, and those the estimates put out of order."""
    pairs, wrong = 0, []
    for a in table:
        for b in table:
            if not a["true_modulus_pa"] < b["true_modulus_pa"]:
                continue
            pairs += 1
            ea, eb = a["modulus_pa"], b["modulus_pa"]
            if ea is None or eb is None:
                wrong.append(f"{a['object']} < {b['object']}: not estimated")
            elif a["bound"] or ea >= eb:
                # a lower bound for the softer one leaves the order unknown
                wrong.append(f"{a['object']} ({_value(a)}) < {b['object']} ({_value(b)})")
    return {"pairs": pairs, "in_order": pairs - len(wrong), "out_of_order": wrong}


def _value(t: dict[str, Any]) -> str:
    return f"{'at least ' if t['bound'] else ''}{t['modulus_pa']:.3g} Pa"


def _progress_note(case: BenchRun, run: dict[str, Any]) -> str:
    row = probe_result(Path(case.run_dir))
    said = (f"{row.get('klass')} k={row.get('stiffness_n_per_mm')} N/mm E={row.get('modulus_pa')} Pa"
            if row.get("modulus_pa") else f"refused: {row.get('refused') or run['reason']}")
    return f"{case.label}: {said} ({run['wall_s']} s)"


def main(argv: list[str] | None = None) -> int:
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import find_recipe, trees_root

    p = sim_bench_parser("stiffness", __doc__, seeds=5, timeout_s=30.0,
                         keep_help="keep the run folders here (each has images/stiffness.png)")
    add_catalogue_options(p, "sim_848", ": the probe measures the pads' gap in the image", "stiffness_probe.yaml")
    p.add_argument("--plot", type=Path, help="also draw every probe's estimate against the catalogue (PNG)")
    p.add_argument("--calibrate", action="store_true",
                   help="measure the hand first (for deformation: travel) instead of the stored calibration")
    add_executor_options(p)
    args = p.parse_args(argv)
    names = catalogue_names(args)
    recipe_path = str(find_recipe(args.recipe, args.root) if args.recipe else trees_root() / "stiffness_probe.yaml")
    load_recipe(recipe_path, roots=args.root)  # a broken recipe is reported here, once, not by every worker
    moduli = true_moduli(names)
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        hand_cal = str(calibrate_hand(Path(tmp) / "sim.hand.yaml")) if args.calibrate else None
        cases = [BenchRun(recipe_path, name, seed, str(root / f"{name}-{seed}"), args.timeout_s, hand_cal, args.cell,
                          label=f"{name} seed {seed}", roots=tuple(args.root))
                 for name in names for seed in seed_range(args)]
        runs, _timing = run_bench(cases, args, _progress_note)
        rows = [{"object": c.item, "seed": c.seed, "true_modulus_pa": moduli[str(c.item)], "wall_s": run["wall_s"],
                 **probe_result(Path(c.run_dir))} for c, run in zip(cases, runs, strict=True)]
    table = summarise(rows)
    order = ranking(table)
    if args.plot:
        from vfgrasp_bt.app.report import plot_stiffness_bench

        print(f"plot: {plot_stiffness_bench(rows, MAX_SPREAD, args.plot)}", file=sys.stderr)
    repeatable = all(t["modulus_spread"] is not None and t["modulus_spread"] <= MAX_SPREAD
                     for t in table if t["runs"] > 1 and not math.isinf(t["true_modulus_pa"]))
    if args.json:
        json.dump({"objects": table, "ranking": order, "repeatable": repeatable, "runs": rows}, sys.stdout,
                  indent=2, default=str)
        print()
    else:
        print(f"{'object':18} {'true E Pa':>10} {'probes':>7} {'k N/mm':>9} {'E Pa':>10} {'spread':>7}  class")
        for t in sorted(table, key=lambda t: t["true_modulus_pa"]):
            true = "rigid" if math.isinf(t["true_modulus_pa"]) else f"{t['true_modulus_pa']:.3g}"
            ge = ">=" if t["bound"] else ""
            k = f"{ge}{t['stiffness_n_per_mm']:.3g}" if t["stiffness_n_per_mm"] else "-"
            e = f"{ge}{t['modulus_pa']:.3g}" if t["modulus_pa"] else "-"
            sp = f"{100 * t['modulus_spread']:.0f} %" if t["modulus_spread"] is not None else "-"
            print(f"{t['object']:18} {true:>10} {t['classified']:>3}/{t['runs']:<3} {k:>9} {e:>10} {sp:>7}  "
                  f"{','.join(t['classes'])}")
            for why in t["refused"]:
                print(f"{'':18}   refused: {why}")
        print(f"ranking: {order['in_order']}/{order['pairs']} pairs in the catalogue's order")
        for w in order["out_of_order"]:
            print(f"  out of order: {w}")
        print(f"repeatable within {100 * MAX_SPREAD:.0f} % across seeds: {'yes' if repeatable else 'no'}")
    return 0 if not order["out_of_order"] and repeatable else 2
