"""`vfgrasp bench adaptive [--json] [--seeds N] [--objects a,b | --objects-dir DIR | --family NAME]`: the
generic recipe `trees/adaptive.yaml` on every catalogue object of the simulated cell (or the object
files in DIR, or items drawn from product families), N seeds each, domain-randomised per seed unless
--no-randomise.

Success = the run succeeded, and by ground truth the item was lifted, placed, not dropped and not
damaged. Per object: successes / runs, the estimated stiffness (N/mm) and modulus (Pa) with
their spread across seeds (max/min - 1), the class, the hold target and the peak pad force
against the item's limit. Progress goes to stderr, the table (or JSON) to stdout.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from vfgrasp_bt.app.bench._args import (
    add_catalogue_options,
    add_item_options,
    catalogue_names,
    chosen_items,
    seed_range,
    sim_bench_parser,
)
from vfgrasp_bt.app.bench._runs import BenchRun, add_executor_options, run_bench

if TYPE_CHECKING:
    from drivers.sim.catalogue import ObjectSpec


def item_name(item: str | ObjectSpec) -> str:
    return item if isinstance(item, str) else item.name


def run_one(recipe: Any, item: str | ObjectSpec, seed: int, run_dir: Path, timeout_s: float,
            hand_calibration: Path | None = None, cell_name: str = "sim", randomise: bool = False) -> dict[str, Any]:
    """One run of `recipe` on `item` (a catalogue name, or a spec); `randomise` draws the item's values
    and the scene for `seed` (the row then says what was drawn: `randomised`)."""
    import py_trees

    from drivers.cell import load_cell_config
    from drivers.sim.cell import make_sim_cell
    from vfgrasp_bt.app.runner import RunOptions, run_recipe

    py_trees.blackboard.Blackboard.clear()  # runs in one process must not see each other's keys
    config = load_cell_config(cell_name)
    if hand_calibration is not None:
        config["force"] = {"hand_calibration": str(hand_calibration)}
    cell = make_sim_cell(config, object=item, seed=seed, randomise=randomise)
    t0 = time.perf_counter()
    result = run_recipe(recipe, cell, RunOptions(timeout_s=timeout_s, run_dir=run_dir, frames_every=0,
                                                 quiet=True, handle_signals=False))
    s = result.summary
    truth = s.get("ground_truth") or {}
    stiff = next((e["values"] for e in reversed(s.get("decisions", [])) if e["kind"] == "stiffness"), {})
    target = next((e["values"].get("target_n") for e in reversed(s.get("decisions", []))
                   if e["kind"] == "force_target"), None)
    settled = next((e["values"] for e in s.get("decisions", []) if e["kind"] == "force_settled"), {})
    ok = (result.ok and bool(truth.get("lifted")) and bool(truth.get("placed")) and not truth.get("dropped")
          and not truth.get("damaged"))
    row = {"object": item_name(item), "seed": seed, "success": ok, "outcome": result.outcome,
            "reason": result.reason, "lifted": truth.get("lifted"), "placed": truth.get("placed"),
            "dropped": truth.get("dropped"), "damaged": truth.get("damaged"), "damage": truth.get("damage"),
            "peak_pad_force_n": truth.get("peak_pad_force_n"), "stiffness_n_per_mm": stiff.get("stiffness_n_per_mm"),
            "measured_n_per_mm": stiff.get("measured_n_per_mm"), "modulus_pa": stiff.get("modulus_pa"),
            "class": stiff.get("klass"), "target_n": target, "settle_time_s": settled.get("settle_time_s"),
            "wall_s": round(time.perf_counter() - t0, 2)}
    if "randomised" in truth:
        row["randomised"] = truth["randomised"]
    return row


def _progress_note(case: BenchRun, row: dict[str, Any]) -> str:
    return (f"{case.label}: {'ok' if row['success'] else 'FAIL'} ({row['outcome']}"
            f"{': ' + row['reason'] if row['reason'] else ''}) k={row['stiffness_n_per_mm']} class={row['class']} "
            f"{row['wall_s']} s")


def by_family(rows: list[dict[str, Any]], families: list[str]) -> list[dict[str, Any]]:
    """Successes per product family (items are named <family>_s<seed>_<k>)."""
    out = []
    for fam in families:
        mine = [r for r in rows if r["object"].rsplit("_s", 1)[0] == fam]
        out.append({"family": fam, "items": len({r["object"] for r in mine}), "runs": len(mine),
                    "successes": sum(r["success"] for r in mine)})
    return out


def calibrate_hand(out: Path) -> Path:
    """Measure the simulated hand first (`vfgrasp calibrate hand --cell sim`): the hand may change."""
    import contextlib

    from vfgrasp_bt.app.cli import main as cli_main

    with contextlib.redirect_stdout(sys.stderr):  # the bench's stdout is its table or JSON alone
        code = cli_main(["calibrate", "hand", "--cell", "sim", "--out", str(out)])
    if code != 0:
        raise SystemExit(f"error: hand calibration failed (exit {code})")
    return out


def spread(values: list[float]) -> float | None:
    v = [x for x in values if x]
    return (max(v) / min(v) - 1.0) if len(v) >= 2 else None


def summarise(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for name in dict.fromkeys(r["object"] for r in rows):
        mine = [r for r in rows if r["object"] == name]
        ks = [r["stiffness_n_per_mm"] for r in mine if r["stiffness_n_per_mm"]]
        es = [r["modulus_pa"] for r in mine if r["modulus_pa"]]
        settles = sorted(float(r["settle_time_s"]) for r in mine if r.get("settle_time_s") is not None)
        out.append({"object": name, "runs": len(mine), "successes": sum(r["success"] for r in mine),
                    "success_rate": sum(r["success"] for r in mine) / len(mine),
                    "stiffness_n_per_mm": sorted(ks)[len(ks) // 2] if ks else None,
                    "modulus_pa": sorted(es)[len(es) // 2] if es else None, "modulus_spread": spread(es),
                    "classes": sorted({str(r["class"]) for r in mine}),
                    "settle_median_s": settles[len(settles) // 2] if settles else None,
                    "settle_max_s": settles[-1] if settles else None,
                    "failures": sorted({r["reason"] or ("damaged" if r["damaged"] else "not placed")
                                        for r in mine if not r["success"]})})
    return out


def main(argv: list[str] | None = None) -> int:
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import find_recipe, trees_root

    p = sim_bench_parser("adaptive", __doc__, seeds=10, timeout_s=60.0)
    add_catalogue_options(p, "sim", "; sim_848 for deformation: image", "adaptive.yaml")
    add_item_options(p)
    p.add_argument("--no-calibrate", action="store_true",
                   help="use the cell's stored hand calibration instead of measuring the hand first")
    add_executor_options(p)
    args = p.parse_args(argv)
    items: list[str | ObjectSpec] = list(chosen_items(p, args) or catalogue_names(args))
    recipe_path = str(find_recipe(args.recipe, args.root) if args.recipe else trees_root() / "adaptive.yaml")
    load_recipe(recipe_path, roots=args.root)  # a broken recipe is reported here, once, not by every worker
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        hand_cal = None
        if not args.no_calibrate:
            hand_cal = str(calibrate_hand(Path(tmp) / "sim.hand.yaml"))
        cases = [BenchRun(recipe_path, item, seed, str(root / f"{item_name(item)}-{seed}"), args.timeout_s, hand_cal,
                          args.cell, args.randomise, f"{item_name(item)} seed {seed}", tuple(args.root))
                 for item in items for seed in seed_range(args)]
        rows, timing = run_bench(cases, args, _progress_note)
    table = summarise(rows)
    families = by_family(rows, sorted({item_name(i).rsplit("_s", 1)[0] for i in items})) if args.family else None
    if args.json:
        out: dict[str, Any] = {"objects": table, "runs": rows, "executor": timing.as_dict()}
        if families is not None:
            out["families"] = families
        json.dump(out, sys.stdout, indent=2, default=str)
        print()
    else:
        print(f"{'object':18} {'success':>9} {'k N/mm':>9} {'E Pa':>10} {'spread':>7} {'settle s':>10}  class")
        for t in table:
            k = f"{t['stiffness_n_per_mm']:.3g}" if t["stiffness_n_per_mm"] else "-"
            e = f"{t['modulus_pa']:.3g}" if t["modulus_pa"] else "-"
            sp = f"{100 * t['modulus_spread']:.0f} %" if t["modulus_spread"] is not None else "-"
            st = (f"{t['settle_median_s']:.2f}/{t['settle_max_s']:.2f}" if t["settle_median_s"] is not None
                  else "-")
            print(f"{t['object']:18} {t['successes']:>4}/{t['runs']:<4} {k:>9} {e:>10} {sp:>7} {st:>10}  "
                  f"{','.join(t['classes'])}")
    total = sum(t["successes"] for t in table)
    runs = sum(t["runs"] for t in table)
    if not args.json and families is not None:
        for f in families:
            print(f"family {f['family']:16} {f['successes']:>4}/{f['runs']:<4} ({f['items']} items)")
    if not args.json:
        settles = [float(r["settle_time_s"]) for r in rows if r.get("settle_time_s") is not None]
        within = sum(v <= 0.5 for v in settles)
        print(f"total {total}/{runs} ({100 * total / max(runs, 1):.0f} %, the acceptance asks 95 %); "
              f"servo settled within 10 % in {within}/{len(settles)} runs within 0.5 s "
              f"(settle s: median/max)")
    return 0 if runs and total / runs >= 0.95 else 2
