"""The sweep spec: a YAML file naming a recipe, the parameters to vary (a grid of values, random draws
from a range, or a fixed value), the items, cells and seeds (format: docs/sweeps.md).

It is checked like a recipe before anything runs: every problem at once with file:line:column and
"did you mean"; each parameter path against the recipe's params, and each value by loading the recipe
with it, then converted to the declaration of the stage parameter it reaches (units to the declared
unit, ranges checked; an integer parameter draws integers).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import FileProblem, Location, Problem, did_you_mean
from vfgrasp_bt.core.params import POSE_FIELDS, Param, params_of
from vfgrasp_bt.core.types import Pose

if TYPE_CHECKING:
    from drivers.sim.catalogue import ObjectSpec
    from vfgrasp_bt.app.recipe.spec import Recipe

SPEC_KEYS = ("sweep", "description", "recipe", "params", "samples", "sample_seed", "items", "cells", "seeds",
             "randomise", "timeout_s")
AXES = ("grid", "random")
DEFAULT_FAMILY_COUNT = 5


class SweepSpecError(FileProblem):
    """A sweep spec is wrong."""


@dataclass(frozen=True)
class Parameter:
    """One varied (or fixed) recipe parameter: its dotted path, its values (grid or fixed) or range (random),
    and the declaration it reaches (None where no stage takes it whole)."""

    path: str
    kind: str  # "grid", "random" or "fixed"
    values: tuple[Any, ...] = ()
    low: Any = None
    high: Any = None
    declaration: Param | None = None

    @property
    def unit(self) -> str:
        unit = self.declaration.unit if self.declaration is not None else ""
        return "" if unit == "1" else unit


@dataclass(frozen=True)
class Item:
    """An item of the study: `value` goes to the simulated cell (a catalogue name or a spec)."""

    label: str
    value: str | ObjectSpec
    key: str  # the label and a digest of the item's description (the case id's part)


@dataclass(frozen=True)
class Study:
    """A checked sweep spec."""

    name: str
    spec: Path
    recipe: Path
    recipe_sha256: str
    parameters: tuple[Parameter, ...]
    items: tuple[Item, ...]
    cells: tuple[tuple[str, str], ...]  # (as given, digest of the loaded config)
    seeds: tuple[int, ...]
    samples: int = 0
    sample_seed: int = 0
    randomise: bool = True
    timeout_s: float = 60.0
    description: str = ""


@dataclass
class _Checker:
    """The problems found so far: all are reported together."""

    problems: list[Problem] = field(default_factory=list)

    def add(self, loc: Location, message: str, key: str = "") -> None:
        self.problems.append(Problem(loc, message, key=key))


def load_study(path: str | os.PathLike[str]) -> Study:
    """Load and check a sweep spec; raises SweepSpecError listing every problem found."""
    from vfgrasp_bt.app.recipe.loader import load_recipe

    spec = Path(path)
    c = _Checker()
    try:
        data = yamlsafe.load_file(spec)
    except FileProblem as e:
        raise SweepSpecError(e.problems) from None
    if not isinstance(data, yamlsafe.LocDict):
        raise SweepSpecError.at(str(path), f"a sweep spec must be a mapping of {', '.join(SPEC_KEYS)}")
    for k in data:
        if k not in SPEC_KEYS:
            c.add(data.key_loc(k), f"unknown key '{k}'{did_you_mean(str(k), SPEC_KEYS)}", str(k))
    for k in ("recipe", "params"):
        if k not in data:
            c.add(data.loc, f"missing '{k}'", k)
    name = _text(c, data, "sweep", spec.stem)
    description = _text(c, data, "description", "")
    recipe: Recipe | None = None
    if "recipe" in data:
        recipe_path = _recipe_path(c, data, spec)
        if recipe_path is not None:
            try:
                recipe = load_recipe(recipe_path)
            except FileProblem as e:
                c.problems.extend(e.problems)
    samples = _whole(c, data, "samples", 0, least=1)
    sample_seed = _whole(c, data, "sample_seed", 0, least=0)
    parameters = _parameters(c, data, recipe) if "params" in data else ()
    if any(p.kind == "random" for p in parameters) and not samples:
        c.add(data.value_loc("params"), "random parameters need 'samples' (how many draws)", "samples")
    if samples and not any(p.kind == "random" for p in parameters):
        c.add(data.value_loc("samples"), "'samples' draws random parameters, and none is random", "samples")
    items = _items(c, data, spec, recipe)
    cells = _cells(c, data, spec)
    seeds = _seeds(c, data)
    randomise = data.get("randomise", True)
    if not isinstance(randomise, bool):
        c.add(data.value_loc("randomise"), f"'randomise' must be true or false, got {randomise!r}", "randomise")
    timeout_s = _timeout(c, data)
    if c.problems or recipe is None:
        raise SweepSpecError(c.problems)
    return Study(name, spec, recipe.path, recipe.sha256, parameters, items, cells, seeds, samples, sample_seed,
                 bool(randomise), timeout_s, description)


def _text(c: _Checker, data: yamlsafe.LocDict, key: str, default: str) -> str:
    value = data.get(key, default)
    if not isinstance(value, str):
        c.add(data.value_loc(key), f"'{key}' must be text, got {value!r}", key)
        return default
    return value


def _whole(c: _Checker, data: yamlsafe.LocDict, key: str, default: int, least: int) -> int:
    if key not in data:
        return default
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        c.add(data.value_loc(key), f"'{key}' must be a whole number >= {least}, got {value!r}", key)
        return default
    return value


def _recipe_path(c: _Checker, data: yamlsafe.LocDict, spec: Path) -> Path | None:
    """The recipe: a file relative to the spec, or the name of a built-in recipe under trees/."""
    from vfgrasp_bt.app.recipe.paths import trees_root

    text = data["recipe"]
    if not isinstance(text, str) or not text.strip():
        c.add(data.value_loc("recipe"), f"'recipe' must be a file path or a recipe name, got {text!r}", "recipe")
        return None
    given = spec.parent / text
    if given.is_file():
        return given
    builtin = trees_root() / f"{text}.yaml"
    if Path(text).suffix not in (".yaml", ".yml") and builtin.is_file():
        return builtin
    names = sorted(p.stem for p in trees_root().glob("*.yaml"))
    c.add(data.value_loc("recipe"), f"recipe '{text}' not found (looked for {given} and trees/{text}.yaml)"
                                    f"{did_you_mean(text, names)}", "recipe")
    return None


def _parameters(c: _Checker, data: yamlsafe.LocDict, recipe: Recipe | None) -> tuple[Parameter, ...]:
    raw = data["params"]
    if not isinstance(raw, yamlsafe.LocDict) or not raw:
        c.add(data.value_loc("params"), "'params' must map recipe parameter paths (e.g. squeeze_thresholds.ifg3) "
                                        "to {grid: [values]}, {random: [low, high]} or a value", "params")
        return ()
    out = []
    for key, body in raw.items():
        loc = raw.key_loc(key)
        path = str(key)
        if isinstance(body, yamlsafe.LocDict) and len(body) == 1 and next(iter(body)) in AXES:
            kind = str(next(iter(body)))
            given, where = body[kind], body.value_loc(kind)
        elif isinstance(body, yamlsafe.LocDict) and any(k in AXES for k in body):
            c.add(body.loc, f"params.{path}: one of grid or random, alone (got {', '.join(map(str, body))})", path)
            continue
        else:
            kind, given, where = "fixed", body, raw.value_loc(key)
        if kind == "grid" and (not isinstance(given, list) or not given):
            c.add(where, f"params.{path}: grid takes a list of values, got {given!r}", path)
            continue
        if kind == "random" and (not isinstance(given, list) or len(given) != 2):
            c.add(where, f"params.{path}: random takes [low, high], got {given!r}", path)
            continue
        if recipe is None:
            continue  # the recipe's own problems are reported; its parameters cannot be checked
        out.append(_parameter(c, recipe, path, kind, given, loc, where))
    return tuple(p for p in out if p is not None)


def _parameter(c: _Checker, recipe: Recipe, path: str, kind: str, given: Any, loc: Location,
               where: Location) -> Parameter | None:
    """Check every value (each grid value, both ends of a range, the fixed value) by loading the recipe
    with it, then convert them to the declaration they reach."""
    from vfgrasp_bt.app.recipe.loader import load_recipe_with_overrides

    if kind == "fixed":
        values, locs = [given], [where]
    else:
        values = list(given)
        locs = [given.item_loc(i) if isinstance(given, yamlsafe.LocList) else where for i in range(len(values))]
    decl: Param | None = None
    before = len(c.problems)
    for value, at in zip(values, locs, strict=True):
        try:
            loaded = load_recipe_with_overrides(recipe.path, {path: value}, {path: at})
        except FileProblem as e:
            for p in e.problems:  # a path the params lack is the key's mistake, once whatever the values
                p = Problem(loc, p.message, key=p.key) if p.key == f"params.{path}" and not p.node_path else p
                if p not in c.problems:
                    c.problems.append(p)
            continue
        decl = decl or reached(loaded, path, at)
    if len(c.problems) > before:
        return None
    coerced = [_coerce(decl, value, path, at, c) for value, at in zip(values, locs, strict=True)]
    if len(c.problems) > before:
        return None
    if kind != "random":
        return Parameter(path, kind, tuple(coerced), declaration=decl)
    low, high = coerced
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (low, high)):
        unit = "" if decl is not None else " (no stage takes this parameter whole, so no unit is known: plain numbers)"
        c.add(where, f"params.{path}: random takes two numbers{unit}, got {given!r}", path)
        return None
    if not low < high:
        c.add(where, f"params.{path}: random [low, high] needs low < high, got {given!r}", path)
        return None
    return Parameter(path, kind, (), low, high, decl)


def _coerce(decl: Param | None, value: Any, path: str, at: Location, c: _Checker) -> Any:
    """`value` as the stage receives it (numbers in the declared unit); as written where no declaration is
    known, and null (the stage's default) as null."""
    from vfgrasp_bt.app.recipe.spec import plain
    from vfgrasp_bt.core.errors import ParameterError

    if decl is None or value is None:
        return plain(value)
    try:
        return plain(decl.coerce(value, path))
    except ParameterError as e:
        c.add(at, f"params.{e}", path)
        return value


def reached(recipe: Recipe, path: str, at: Location) -> Param | None:
    """The declaration of the stage parameter the override of `path` (set at `at`) reaches whole: a node
    parameter whose value came from that override, followed into the fields the path names. None when no
    stage takes it whole (e.g. it is spliced into a larger value)."""
    from behaviours.registry import default_registry
    from vfgrasp_bt.app.recipe.controls import CONTROLS

    registry = default_registry()
    rest = path.split(".")[1:]
    for node in recipe.nodes():
        cls = CONTROLS.get(node.tag) or registry.get(node.tag)
        if cls is None:
            continue
        for name, origin in node.origins.items():
            if origin.location != at:
                continue
            decl: Param | None = cls.param_map().get(name)
            value = node.params.get(name)
            for part in rest:
                decl, value = _field(value, part)
                if decl is None:
                    break
            if decl is not None:
                return decl
    return None


def _field(value: Any, part: str) -> tuple[Param | None, Any]:
    if isinstance(value, Pose) and part in POSE_FIELDS:
        return Param(part, float, unit=POSE_FIELDS[part]), getattr(value, part)
    if dataclasses.is_dataclass(value) and not isinstance(value, type) and part in params_of(type(value)):
        return params_of(type(value))[part], getattr(value, part)
    return None, None


def _items(c: _Checker, data: yamlsafe.LocDict, spec: Path, recipe: Recipe | None) -> tuple[Item, ...]:
    raw = data.get("items")
    if raw is None:
        default = (recipe.object or {}).get("sim") if recipe is not None else None
        if recipe is not None and not default:
            c.add(data.loc, "missing 'items' (the recipe names no object.sim to default to)", "items")
        return (_catalogue_item(c, str(default), data.loc),) if default else ()
    if isinstance(raw, (str, yamlsafe.LocDict)):
        raw, locs = [raw], [data.value_loc("items")]
    elif isinstance(raw, yamlsafe.LocList) and raw:
        locs = [raw.item_loc(i) for i in range(len(raw))]
    else:
        c.add(data.value_loc("items"), "'items' must be a list of catalogue names, object files (.yaml) or "
                                       "{family: NAME, count: N, seed: S}", "items")
        return ()
    out: list[Item] = []
    for value, loc in zip(raw, locs, strict=True):
        if isinstance(value, yamlsafe.LocDict):
            out += _family_items(c, value)
        elif isinstance(value, str) and value.endswith((".yaml", ".yml")):
            out += [i for i in [_file_item(c, spec.parent / value, value, loc)] if i is not None]
        elif isinstance(value, str):
            out += [i for i in [_catalogue_item(c, value, loc)] if i is not None]
        else:
            c.add(loc, f"an item is a catalogue name, an object file or {{family: NAME}}, got {value!r}", "items")
    labels = [i.label for i in out]
    for label in sorted({x for x in labels if labels.count(x) > 1}):
        c.add(data.value_loc("items"), f"item '{label}' is listed twice", "items")
    return tuple(out)


def _item(spec: ObjectSpec, value: str | ObjectSpec) -> Item:
    text = repr(dataclasses.replace(spec, path=""))  # where the file sits does not change the item
    return Item(spec.name, value, f"{spec.name}:{hashlib.sha256(text.encode()).hexdigest()[:12]}")


def _catalogue_item(c: _Checker, name: str, loc: Location) -> Item | None:
    from drivers.sim.catalogue import load_object

    try:
        return _item(load_object(name), name)
    except FileProblem as e:
        first = e.problems[0]
        if len(e.problems) == 1 and first.location.file == name:
            c.add(loc, f"item '{name}': {first.message}", "items")
        else:
            c.problems.extend(e.problems)
        return None


def _file_item(c: _Checker, path: Path, text: str, loc: Location) -> Item | None:
    from drivers.sim.catalogue import load_object_file

    if not path.is_file():
        c.add(loc, f"object file '{text}' not found (looked for {path})", "items")
        return None
    try:
        spec = load_object_file(path)
    except FileProblem as e:
        c.problems.extend(e.problems)
        return None
    return _item(spec, spec)


def _family_items(c: _Checker, body: yamlsafe.LocDict) -> list[Item]:
    from drivers.sim.family import family_names, load_family
    from drivers.sim.generate import generate

    for k in body:
        if k not in ("family", "count", "seed"):
            c.add(body.key_loc(k), f"unknown item key '{k}'{did_you_mean(str(k), ('family', 'count', 'seed'))}",
                  "items")
    name = body.get("family")
    count, seed = _whole(c, body, "count", DEFAULT_FAMILY_COUNT, 1), _whole(c, body, "seed", 0, 0)
    if not isinstance(name, str) or name not in family_names():
        names = family_names()
        c.add(body.value_loc("family") if "family" in body else body.loc,
              f"no product family {name!r}{did_you_mean(str(name), names)}; families: {', '.join(names)}", "items")
        return []
    try:
        return [_item(g.spec, g.spec) for g in generate(load_family(name), count, seed)]
    except FileProblem as e:
        c.problems.extend(e.problems)
        return []


def _cells(c: _Checker, data: yamlsafe.LocDict, spec: Path) -> tuple[tuple[str, str], ...]:
    from drivers.cell import load_cell_config

    raw = data.get("cells", "sim")
    given = [raw] if isinstance(raw, str) else raw
    if not isinstance(given, list) or not given or not all(isinstance(x, str) for x in given):
        c.add(data.value_loc("cells"), f"'cells' must be a cell config name or file, or a list of them, got {raw!r}",
              "cells")
        return ()
    out = []
    for i, name in enumerate(given):
        loc = given.item_loc(i) if isinstance(given, yamlsafe.LocList) else data.value_loc("cells")
        local = spec.parent / name
        target = str(local) if name.endswith((".yaml", ".yml")) and local.is_file() else name
        try:
            config = load_cell_config(target)
        except FileProblem as e:
            first = e.problems[0]
            c.add(loc, f"cell '{name}': {first.message}", "cells") if first.location.file == target \
                else c.problems.extend(e.problems)
            continue
        if config.get("kind") != "sim":
            c.add(loc, f"cell '{name}' is a {config.get('kind')!r} cell: a sweep runs on simulated cells "
                       "(ground truth judges every case)", "cells")
            continue
        digest = hashlib.sha256(json.dumps(config, sort_keys=True, default=str).encode()).hexdigest()[:12]
        out.append((target, digest))
    return tuple(out)


def _seeds(c: _Checker, data: yamlsafe.LocDict) -> tuple[int, ...]:
    """`seeds: 3` (0, 1, 2), a list `[0, 5, 9]` or `{first: 10, count: 5}`."""
    raw = data.get("seeds", 1)
    loc = data.value_loc("seeds")
    if isinstance(raw, int) and not isinstance(raw, bool) and raw >= 1:
        return tuple(range(raw))
    if isinstance(raw, list) and raw and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in raw):
        if len(set(raw)) != len(raw):
            c.add(loc, f"'seeds' lists a seed twice: {raw!r}", "seeds")
        return tuple(raw)
    if isinstance(raw, yamlsafe.LocDict) and set(raw) <= {"first", "count"} and "count" in raw:
        first, count = _whole(c, raw, "first", 0, 0), _whole(c, raw, "count", 1, 1)
        return tuple(range(first, first + count))
    c.add(loc, f"'seeds' must be a count (3: seeds 0-2), a list of seeds or {{first: F, count: N}}, got {raw!r}",
          "seeds")
    return ()


def _timeout(c: _Checker, data: yamlsafe.LocDict) -> float:
    from vfgrasp_bt.core.errors import ParameterError
    from vfgrasp_bt.core.params import coerce

    try:
        return float(coerce(data.get("timeout_s", 60.0), float, "timeout_s", "s", (0.1, 3600.0)))
    except ParameterError as e:
        c.add(data.value_loc("timeout_s"), str(e), "timeout_s")
        return 60.0
