"""Load a recipe file into a validated `Recipe`, reporting ALL problems at once.

Checks, in one pass: YAML syntax and safety (yamlsafe), top-level keys, `extends` chains (deep
merge of limits / perception / params / object with provenance; cycles), limits and perception
fields (types, units, ranges), the tree (tags, parameters, `$` references, arity, includes with
`with:`, include cycles, paths outside the recipe root), the file's own params that the tree does
not use (unused), and the data flow. Every problem names file:line:column, node path and key, with
"did you mean" for near misses. A null value means "not set here" (nodes).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from behaviours.registry import Registry, default_registry
from vfgrasp_bt.app.recipe import sections
from vfgrasp_bt.app.recipe.context import Context, shown
from vfgrasp_bt.app.recipe.dataflow import check_data_flow
from vfgrasp_bt.app.recipe.merge import History, deep_merge, leaves
from vfgrasp_bt.app.recipe.nodes import SUBTREE_KEYS, check_subtree_keys, parse_node, subtree_scope
from vfgrasp_bt.app.recipe.paths import recipe_roots
from vfgrasp_bt.app.recipe.refs import Scope
from vfgrasp_bt.app.recipe.spec import NodeSpec, Origin, Recipe, Setting
from vfgrasp_bt.app.recipe.unused import check_unused_params
from vfgrasp_bt.core.errors import Location, Problem, RecipeError, did_you_mean
from vfgrasp_bt.core.params import params_of
from vfgrasp_bt.core.yamlsafe import LocDict

TOP_LEVEL_KEYS = ("recipe", "version", "description", "extends", "object", "limits", "perception",
                  "params", "tree")
MERGED = ("object", "limits", "perception", "params")
VERSIONS = (1,)
MAX_NAME_CHARS = 100


@dataclass
class _Layer:
    """One file of an `extends` chain."""

    path: Path
    data: LocDict


def _check_top(data: LocDict, ctx: Context) -> None:
    for k in data:
        if k not in TOP_LEVEL_KEYS:
            hint = " (a subtree file; recipes include it with 'include:')" if k == "subtree" else \
                did_you_mean(str(k), TOP_LEVEL_KEYS)
            ctx.add(data.key_loc(k), f"unknown top-level key '{k}'{hint}", key=str(k))
    _check_version(data, ctx)
    for k in ("recipe", "description"):
        if k in data and not isinstance(data[k], str):
            ctx.add(data.value_loc(k), f"'{k}' must be text, got {shown(data[k])}", key=k)
    if isinstance(data.get("recipe"), str) and name_problem(data["recipe"]):
        ctx.add(data.value_loc("recipe"), f"recipe name {shown(data['recipe'])} {name_problem(data['recipe'])} "
                                          "(it names the run folder)", key="recipe")


def name_problem(name: str) -> str:
    """Why `name` cannot be a recipe's name ('' when it can): it goes into a run folder's path."""
    if not name.strip():
        return "is empty"
    if len(name) > MAX_NAME_CHARS:
        return f"is {len(name)} characters long (at most {MAX_NAME_CHARS})"
    if any(ord(c) < 32 or ord(c) == 127 for c in name):
        return "contains a control character"
    if "/" in name or "\\" in name:
        return "contains a path separator"
    if ".." in name:
        return "contains '..'"
    return ""


def _check_version(data: LocDict, ctx: Context) -> None:
    if "version" in data and (data["version"] not in VERSIONS or isinstance(data["version"], bool)):
        ctx.add(data.value_loc("version"), f"unsupported recipe version {shown(data['version'])} "
                                           f"(this vfgrasp-bt reads version {', '.join(map(str, VERSIONS))})",
                key="version")


def _chain(path: Path, ctx: Context) -> list[_Layer]:
    """The extends chain from the base-most file to `path`."""
    layers: list[_Layer] = []
    seen: list[Path] = []
    current: Path | None = path
    loc: Location | None = None
    while current is not None:
        if current in seen:
            chain = " -> ".join(ctx.name(p) for p in [*seen[seen.index(current):], current])
            ctx.add(loc or Location(ctx.name(current)), f"extends cycle: {chain}", key="extends")
            break
        seen.append(current)
        data = ctx.load(current, loc)
        if data is None:  # reported by the load (unreadable, YAML, empty)
            break
        if not isinstance(data, LocDict):
            ctx.add(Location(ctx.name(current), 1, 1), "a recipe must be a mapping of top-level keys "
                                                       f"({', '.join(TOP_LEVEL_KEYS)})")
            break
        _check_top(data, ctx)
        layers.append(_Layer(current, data))
        if "extends" not in data:
            break
        loc = data.value_loc("extends")
        current = ctx.find(data["extends"], current, loc, "extends", key="extends")
    return layers[::-1]


def _merged(section: str, layers: list[_Layer], history: History) -> tuple[Any, Location]:
    merged: Any = None
    loc = Location(layers[-1].data.loc.file) if layers else Location("<recipe>")
    for layer in layers:
        if section not in layer.data:
            continue
        value, loc = layer.data[section], layer.data.value_loc(section)
        if isinstance(merged, LocDict) and isinstance(value, LocDict):
            merged = deep_merge(merged, value, section, history)
        else:
            merged = value
    return merged, loc


def _settings(section: str, raw: Any, effective: dict[str, Any], units: dict[str, str],
              history: History) -> list[Setting]:
    out = []
    given: dict[str, tuple[Any, Location]] = {}
    if isinstance(raw, LocDict):
        for k, v in raw.items():
            given.update(leaves(v, f"{section}.{k}", raw.value_loc(k)))
    given_top = {str(k) for k in raw} if isinstance(raw, LocDict) else set()
    for name, value in effective.items():
        key = f"{section}.{name}"
        if name in given_top and key in given:
            origin = Origin(given[key][1])
        elif name in given_top:  # a mapping value (params.squeeze): one row per leaf below
            for leaf, (v, loc) in given.items():
                if leaf.startswith(key + "."):
                    out.append(Setting(leaf, v, "", Origin(loc), tuple(history.get(leaf, ()))))
            continue
        else:
            origin = Origin(None, "default")
        out.append(Setting(key, value, units.get(name, ""), origin, tuple(history.get(key, ()))))
    return out


def _declared(section: Any) -> tuple[dict[str, Any], dict[str, str]]:
    """A dataclass section's effective values and their units, from its field declarations."""
    decl = params_of(type(section))
    return {k: getattr(section, k) for k in decl}, {k: p.unit for k, p in decl.items()}


def _context(path: Path, registry: Registry | None, roots: Sequence[str | os.PathLike[str]]) -> Context:
    reg = registry if registry is not None else default_registry()
    return Context(reg, recipe_roots(path, roots))


def _given(path: str | os.PathLike[str]) -> tuple[Path, bool]:
    """The file named on the command line, resolved, and whether there is one to read; a path the
    file system refuses (too long, a NUL byte, a symlink loop) counts as one, so that reading it
    reports why."""
    p = Path(path)
    try:
        p.stat()
        return p.resolve(), True
    except (FileNotFoundError, NotADirectoryError):
        return p, False
    except (OSError, RuntimeError, ValueError):
        return p, True


def load_recipe(path: str | os.PathLike[str], registry: Registry | None = None,
                roots: Sequence[str | os.PathLike[str]] = ()) -> Recipe:
    """Load, merge and validate a recipe; raises RecipeError listing every problem found. `roots`:
    folders searched for `extends` and `include` after the recipe's own root, before
    $VFGRASP_TREES and the built-in trees (`paths`)."""
    p, exists = _given(path)
    ctx = _context(p, registry, roots)
    recipe = _load(p, ctx, require_tree=True, exists=exists)
    if ctx.problems or recipe is None:
        raise RecipeError(ctx.problems or [Problem(Location(ctx.name(p)), "no recipe to run in this file")])
    return recipe


def _load(path: Path, ctx: Context, require_tree: bool, exists: bool = True) -> Recipe | None:
    if not exists:
        ctx.add(Location(str(path)), "recipe file not found")
        return None
    layers = _chain(path, ctx)
    if not layers:
        return None
    top = layers[-1]
    if "subtree" in top.data and "recipe" not in top.data:
        return None  # reported by _check_top
    history: History = {}
    raw = {s: _merged(s, layers, history) for s in MERGED}
    limits = sections.build_limits(*raw["limits"], ctx)
    perception = sections.build_perception(*raw["perception"], ctx)
    params = sections.build_free("params", *raw["params"], ctx)
    obj = sections.build_free("object", *raw["object"], ctx)

    tree_layer = next((layer for layer in reversed(layers) if "tree" in layer.data), None)
    tree: NodeSpec | None = None
    if tree_layer is None:
        if require_tree and "extends" not in layers[0].data:  # else the broken extends is the problem
            ctx.add(top.data.loc, "the recipe has no 'tree:' (and extends none that has one)", key="tree")
    else:
        origins = {k: Origin(loc) for k, (v, loc) in
                   ((str(k), (params[k], params.value_loc(k))) for k in params)}
        scope = Scope(dict(params), origins, "recipe params")
        ctx.include_stack.append(tree_layer.path)
        tree = parse_node(tree_layer.data["tree"], tree_layer.data.value_loc("tree"), "tree/", scope, ctx,
                          tree_layer.path)
        ctx.include_stack.pop()
        check_unused_params(top.data.get("params"), tree_layer.data["tree"], params, ctx)
        if tree is not None and ctx.check_flow:
            ctx.problems.extend(check_data_flow(tree, ctx.registry))

    name = top.data.get("recipe") if isinstance(top.data.get("recipe"), str) else path.stem
    description = next((layer.data["description"] for layer in reversed(layers)
                        if isinstance(layer.data.get("description"), str)), "")
    settings = [
        *_settings("limits", raw["limits"][0], *_declared(limits), history),
        *_settings("perception", raw["perception"][0], *_declared(perception), history),
        *_settings("params", params, dict(params), {}, history),
        *_settings("object", obj, dict(obj), {}, history),
    ]
    if tree is None:
        return None
    return Recipe(
        name=str(name), path=path, sha256=ctx.sha256(), description=str(description).strip(),
        object=dict(obj), limits=limits, perception=perception, params=dict(params), tree=tree,
        settings=tuple(settings), files=tuple(ctx.files), root=ctx.roots[0],
        version=int(top.data.get("version", 1)) if top.data.get("version") in VERSIONS else 1,
    )


@dataclass(frozen=True)
class Validation:
    """What `validate_file` found: the file's kind and, for a recipe, the loaded Recipe."""

    path: Path
    kind: str  # "recipe", "subtree" or "base" (a recipe without a tree, meant for extends)
    recipe: Recipe | None = None
    nodes: int = 0


def validate_file(path: str | os.PathLike[str], registry: Registry | None = None,
                  roots: Sequence[str | os.PathLike[str]] = ()) -> Validation:
    """Validate any recipe file: a recipe, a base (no tree, for `extends`) or a subtree (checked
    with its parameter defaults; the data flow is checked where it is included)."""
    p, exists = _given(path)
    ctx = _context(p, registry, roots)
    data = ctx.load(p) if exists else None
    if not exists:
        ctx.add(Location(str(path)), "file not found")
    if isinstance(data, LocDict) and "subtree" in data and "recipe" not in data:
        node = _validate_subtree(p, data, ctx)
        if ctx.problems:
            raise RecipeError(ctx.problems)
        return Validation(p, "subtree", None, sum(1 for _ in node.walk()) if node else 0)
    if data is None and ctx.problems:
        raise RecipeError(ctx.problems)
    has_tree = isinstance(data, LocDict) and ("tree" in data or "extends" in data)
    recipe = _load(p, ctx, require_tree=has_tree)
    if ctx.problems:
        raise RecipeError(ctx.problems)
    if recipe is None:
        return Validation(p, "base")
    return Validation(p, "recipe", recipe, sum(1 for _ in recipe.nodes()))


def _validate_subtree(path: Path, data: LocDict, ctx: Context) -> NodeSpec | None:
    if not check_subtree_keys(data, "", ctx):
        return None
    _check_version(data, ctx)
    name = str(data.get("subtree"))
    empty = Scope({}, {}, "no parameters")
    scope = subtree_scope(data, ctx.name(path), None, empty, ctx, f"{name}", standalone=True)
    ctx.include_stack.append(path)
    node = parse_node(data["tree"], data.value_loc("tree"), f"{name}/", scope, ctx, path)
    ctx.include_stack.pop()
    return node


SWEEP_OVERRIDE = "sweep override"


def load_recipe_with_overrides(path: str | os.PathLike[str], overrides: Mapping[str, Any],
                               at: Mapping[str, Location] | None = None, registry: Registry | None = None,
                               roots: Sequence[str | os.PathLike[str]] = ()) -> Recipe:
    """`load_recipe` with `overrides` ({'squeeze_thresholds.ifg3': 0.45, 'squeeze_speed': 0.03}: dotted
    paths into the recipe's effective params) layered over its params, as one more `extends` layer
    would be, and checked the same way. Each path must be one the params already have; a problem an
    override causes is reported at its place in `at` (e.g. the sweep spec that asked for it), and the
    settings it changed say 'sweep override' with the values it replaced."""
    plain = load_recipe(path, registry, roots)
    where = {k: (at or {}).get(k, Location("<overrides>")) for k in overrides}
    problems = [p for k in overrides if (p := _override_problem(plain.params, k, list(overrides), where[k]))]
    if problems:
        raise RecipeError(problems)
    ctx = _context(plain.path, registry, roots)
    data = ctx.load(plain.path)  # cached: the load below reads this copy, with the overrides merged in
    layer = _override_layer(overrides, where)
    history: History = {}
    own = data.get("params")
    data["params"] = deep_merge(own, layer, "params", history) if isinstance(own, LocDict) else layer
    if "params" not in data.key_locs:
        data.key_locs["params"] = data.value_locs["params"] = layer.loc
    recipe = _load(plain.path, ctx, require_tree=True)
    if ctx.problems or recipe is None:
        raise RecipeError(ctx.problems or [])
    return replace(recipe, settings=tuple(_overridden(s, where, history) for s in recipe.settings))


def _override_problem(params: Mapping[str, Any], key: str, keys: list[str], loc: Location) -> Problem | None:
    """What is wrong with overriding `key` (None: nothing): a path the params do not have, a field of
    a value that is not a mapping, or a path another override already covers."""
    parts = key.split(".")
    covered = next((k for k in keys if k != key and (key.startswith(k + ".") or k.startswith(key + "."))), None)
    if covered is not None:
        return Problem(loc, f"params.{key}: overridden twice (also through '{covered}')", key=f"params.{key}")
    value: Any = params
    for i, part in enumerate(parts):
        have = ".".join(["params", *parts[:i]])
        if not isinstance(value, Mapping):
            what = "null (the stages' defaults)" if value is None else f"{value!r}, not a mapping"
            return Problem(loc, f"params.{key}: {have} is {what}: override it whole", key=f"params.{key}")
        if part not in value:
            what = "the recipe has no parameter" if i == 0 else f"{have} has no field"
            return Problem(loc, f"params.{key}: {what} '{part}'{did_you_mean(part, [str(k) for k in value])}",
                           key=f"params.{key}")
        value = value[part]
    return None


def _override_layer(overrides: Mapping[str, Any], where: Mapping[str, Location]) -> LocDict:
    """The overrides as a `params:` mapping (dotted paths nested), every entry at its location."""
    def located(value: Any, loc: Location) -> Any:
        if isinstance(value, Mapping) and not isinstance(value, LocDict):
            out = LocDict({k: located(v, loc) for k, v in value.items()})
            out.loc, out.key_locs, out.value_locs = loc, dict.fromkeys(out, loc), dict.fromkeys(out, loc)
            return out
        return value

    layer = LocDict()
    layer.loc = next(iter(where.values()), Location("<overrides>"))
    for key, value in overrides.items():
        loc = where[key]
        node = layer
        *heads, last = key.split(".")
        for part in heads:
            if part not in node:
                child = LocDict()
                child.loc = loc
                node[part], node.key_locs[part], node.value_locs[part] = child, loc, loc
            node = node[part]
        node[last], node.key_locs[last], node.value_locs[last] = located(value, loc), loc, loc
    return layer


def _overridden(setting: Setting, where: Mapping[str, Location], history: History) -> Setting:
    key = next((k for k in where if setting.key == f"params.{k}" or setting.key.startswith(f"params.{k}.")), None)
    if key is None:
        return setting
    return replace(setting, origin=Origin(where[key], SWEEP_OVERRIDE),
                   overridden=(*setting.overridden, *history.get(setting.key, ())))


__all__ = ["SUBTREE_KEYS", "SWEEP_OVERRIDE", "TOP_LEVEL_KEYS", "Validation", "load_recipe",
           "load_recipe_with_overrides", "validate_file"]
