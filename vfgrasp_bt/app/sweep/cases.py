"""A study's cases: every combination of parameter values (the grid's product, times the random draws)
with every item, cell and seed, each with a stable id, and the worker's job that runs one.

A case's id is a hash of what decides its result (the recipe's files, the parameter values, the item,
the cell, the seed, randomisation and the time limit): the same case gets the same id in any run, so a
sweep started again on its folder knows which cases are done.
"""

from __future__ import annotations

import hashlib
import json
import random
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from vfgrasp_bt.app.sweep.spec import Item, Parameter, Study
from vfgrasp_bt.core.errors import FileProblem

if TYPE_CHECKING:
    from drivers.sim.catalogue import ObjectSpec
    from vfgrasp_bt.app.recipe.spec import Recipe

# a row's columns after the parameters (results.csv; a results.jsonl row has these keys, "id" and "params")
COLUMNS = ("item", "seed", "cell", "success", "outcome", "reason", "lifted", "placed", "dropped", "damaged",
           "peak_pad_force_n", "index", "index_value", "threshold", "wall_s")


@dataclass(frozen=True)
class SweepCase:
    """One run of a study: everything a worker needs (picklable, for spawned processes and Ray)."""

    id: str
    recipe: str
    params: tuple[tuple[str, Any], ...]
    item: str | ObjectSpec
    item_label: str
    seed: int
    cell: str
    randomise: bool
    timeout_s: float
    run_dir: str = ""  # keep the run folder here ('': a temporary folder)


def columns(study: Study) -> tuple[str, ...]:
    """results.csv's columns: the case id, one per parameter (its path), then `COLUMNS`."""
    return ("id", *(p.path for p in study.parameters), *COLUMNS)


def flat(row: Mapping[str, Any]) -> dict[str, Any]:
    """A row with its parameters as columns of their own (results.csv)."""
    return {"id": row.get("id"), **dict(row.get("params") or {}), **{k: v for k, v in row.items()
                                                                        if k not in ("id", "params")}}


def points(study: Study) -> list[dict[str, Any]]:
    """Every combination of parameter values: the grid's product, times `samples` draws of the random
    parameters (in spec order, from `sample_seed`); a fixed value is in every point."""
    combos: list[dict[str, Any]] = [{}]
    for p in study.parameters:
        if p.kind != "random":
            combos = [{**combo, p.path: v} for combo in combos for v in p.values]
    randoms = [p for p in study.parameters if p.kind == "random"]
    if not randoms:
        return [_in_order(study, combo) for combo in combos]
    rng = random.Random(study.sample_seed)
    draws = [{p.path: _draw(rng, p) for p in randoms} for _ in range(study.samples)]
    return [_in_order(study, {**combo, **draw}) for combo in combos for draw in draws]


def _draw(rng: random.Random, p: Parameter) -> float | int:
    if p.declaration is not None and p.declaration.type is int:
        return rng.randint(int(p.low), int(p.high))
    return p.low + (p.high - p.low) * rng.random()


def _in_order(study: Study, combo: dict[str, Any]) -> dict[str, Any]:
    return {p.path: combo[p.path] for p in study.parameters}


def case_id(study: Study, params: Mapping[str, Any], item: Item, cell: tuple[str, str], seed: int) -> str:
    """A stable hash of what decides a case's result."""
    key = {"recipe": study.recipe_sha256, "params": dict(params), "item": item.key, "cell": cell[1], "seed": seed,
           "randomise": study.randomise, "timeout_s": study.timeout_s}
    return hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()[:16]


def cases(study: Study, runs_dir: Path | None = None) -> list[SweepCase]:
    """Every case of the study: parameter points x items x cells x seeds, in that nesting."""
    out = []
    for params in points(study):
        for item in study.items:
            for cell in study.cells:
                for seed in study.seeds:
                    cid = case_id(study, params, item, cell, seed)
                    out.append(SweepCase(cid, str(study.recipe), tuple(params.items()), item.value,
                                         item.label, seed, cell[0], study.randomise, study.timeout_s,
                                         str(runs_dir / cid) if runs_dir is not None else ""))
    return out


_RECIPES: dict[str, Any] = {}


def _recipe_for(case: SweepCase) -> Recipe:
    """The case's recipe with its parameter values (loaded once per process and point)."""
    from vfgrasp_bt.app.recipe.loader import load_recipe_with_overrides

    key = json.dumps([case.recipe, case.params], sort_keys=True, default=str)
    if key not in _RECIPES:
        _RECIPES[key] = load_recipe_with_overrides(case.recipe, dict(case.params))
    return _RECIPES[key]


def run_case(case: SweepCase) -> dict[str, Any]:
    """A worker's job: one run of the case on the simulated cell, its row."""
    from vfgrasp_bt.app.bench.adaptive import run_one
    from vfgrasp_bt.app.bench.recipes import run_details

    head = {"id": case.id, "params": dict(case.params), "item": case.item_label, "seed": case.seed, "cell": case.cell}
    try:
        recipe = _recipe_for(case)
    except FileProblem as e:  # values each valid alone, refused together
        return {**head, "success": False, "outcome": "invalid", "reason": str(e).splitlines()[0]}
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(case.run_dir) if case.run_dir else Path(tmp) / "run"
        run = run_one(recipe, case.item, case.seed, run_dir, case.timeout_s, None, case.cell, case.randomise)
        details = run_details(run_dir)
    peak = run.get("peak_pad_force_n")
    return {**head, "success": run["success"], "outcome": run["outcome"], "reason": run["reason"],
            "lifted": run["lifted"], "placed": run["placed"], "dropped": run["dropped"], "damaged": run["damaged"],
            "peak_pad_force_n": max(peak.values()) if isinstance(peak, dict) and peak else peak,
            "index": details.get("index"), "index_value": details.get("index_value"),
            "threshold": details.get("threshold"), "wall_s": run["wall_s"]}
