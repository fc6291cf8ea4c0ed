"""Parse and check a recipe's `tree:` into `NodeSpec`s: tags, parameters, arity, includes.

A node is a one-key mapping `tag: {parameters}`; composites take `children:` (a list of at least
one node), decorators `child:` (exactly one node); `include: file` (with optional `with:`) inserts
a subtree file. Node paths read like `tree/sequence[1]/retry/squeeze`: a composite's segment
carries the index of the child taken, an included subtree adds its name.

Null means "not set here", at every level: a node parameter whose value is null (written, or through
a `$name` or `with:` that is null) takes the stage's declared default; a `with:` entry that is null
leaves the subtree parameter to its declaration; a subtree parameter declared null has no value of
its own. A stage parameter without a default then has to be given: a subtree parameter it needs is
reported at the include ("needs parameter ... (give it under 'with:')").
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.recipe.context import BROKEN, UNSET, Context, has_sentinel, shown
from vfgrasp_bt.app.recipe.controls import CONTROLS, INCLUDE, RESERVED_PARAMS
from vfgrasp_bt.app.recipe.refs import Scope, Unset, depth, find_refs, substitute, unescape
from vfgrasp_bt.app.recipe.spec import NodeSpec, Origin
from vfgrasp_bt.core.errors import Location, ParameterError, did_you_mean
from vfgrasp_bt.core.params import Param
from vfgrasp_bt.core.yamlsafe import MAX_DEPTH, LocDict, LocList, loc_of

SUBTREE_KEYS = ("subtree", "version", "description", "params", "tree")
_LABEL = re.compile(r"^[A-Za-z][A-Za-z0-9_.-]*$")
_SEGMENT = re.compile(r"\.([^.\[]+)|\[(\d+)\]")


def locate(value: Any, subkey: str, fallback: Location, unknown: bool = False) -> Location:
    """The position of `value` followed by `subkey` ('.ifg5', '.to.x_mm', '[2]')."""
    loc = fallback
    for m in _SEGMENT.finditer(subkey):
        name, index = m.group(1), m.group(2)
        if isinstance(value, LocDict) and name is not None and name in value:
            last = m.end() == len(subkey)
            loc = value.key_loc(name) if (unknown and last) else value.value_loc(name)
            value = value[name]
        elif isinstance(value, LocList) and index is not None and int(index) < len(value):
            loc = value.item_loc(int(index))
            value = value[int(index)]
        else:
            break
    return loc


def check_params(decl: dict[str, Param], body: LocDict, skip: tuple[str, ...], tag: str, path: str,
                 scope: Scope, ctx: Context, hint: dict[str, str] | None = None,
                 node_loc: Location | None = None) -> tuple[dict[str, Any], dict[str, Origin]]:
    """Coerce every given parameter against its declaration and fill defaults; all problems go
    to `ctx`. Values that refer to unresolved subtree parameters are kept as given."""
    values: dict[str, Any] = {}
    origins: dict[str, Origin] = {}
    for k in body:
        if k in decl or k in skip:
            continue
        extra = (hint or {}).get(str(k), "")
        ctx.add(body.key_loc(k), f"unknown parameter '{k}' for '{tag}'"
                f"{did_you_mean(str(k), decl) if not extra else ''}{extra}", path, str(k))
    for name, p in decl.items():
        if name not in body:
            if p.required:
                default_msg = f"missing required parameter '{name}' for '{tag}'" + (
                    f" ({p.doc})" if p.doc else "")
                ctx.add(node_loc or body.loc, (hint or {}).get(f"missing:{name}", default_msg), path, name)
            else:
                values[name], origins[name] = p.default, Origin(None, "default")
            continue
        loc = body.value_loc(name)
        refs: list[str] = []
        raw = substitute(body[name], scope, ctx, loc, path, name, refs)
        whole_ref = len(refs) == 1 and body[name] == f"${refs[0]}"
        head = refs[0].split(".")[0] if whole_ref else ""
        hops = (*scope.trail.get(head, ()), f"${refs[0]} at {loc}") if whole_ref else ()
        if not whole_ref and any(r.split(".")[0] in scope.unset for r in refs):
            for r in refs:
                if r.split(".")[0] in scope.unset:
                    scope.report_unset(r.split(".")[0], ctx)
            continue
        if raw is None:
            setter = scope.origins[head].location if whole_ref else loc
            if not p.required:
                via = f" via {' -> '.join(hops)}" if hops else ""
                values[name], origins[name] = p.default, Origin(None, f"(null at {setter}{via})")
            elif head in scope.unset:
                scope.report_unset(head, ctx)
            else:
                why = f" (${refs[0]} is null at {setter})" if whole_ref else " (it is null)"
                ctx.add(loc, f"missing required parameter '{name}' for '{tag}'{why}", path, name)
            continue
        note = f"via {' -> '.join(hops)}" if whole_ref else (
            f"via {', '.join('$' + r for r in refs)} at {loc}" if refs else "")
        origin_loc = scope.origins[head].location if whole_ref else loc
        origins[name] = Origin(origin_loc, note)
        if has_sentinel(raw):
            values[name] = raw if raw is not BROKEN else None
            continue
        try:
            values[name] = p.coerce(raw)
        except ParameterError as e:
            sub = e.key[len(name):] if e.key.startswith(name) else ""
            unknown = e.message.startswith("unknown")
            at = locate(raw, sub, origin_loc or loc, unknown)
            via = f" ({note})" if note else ""
            ctx.add(at, f"{e.key or name}: {e.message}{via}", path, e.key or name)
    return values, origins


def _segment(tag: str, body: Any, path_prefix: str, ctx: Context) -> tuple[str, str]:
    label = body.get("name") if isinstance(body, LocDict) else None
    if label is None:
        return tag, ""
    if not isinstance(label, str) or not _LABEL.match(label):
        ctx.add(body.value_loc("name"), f"node name must be a word (letters, digits, _ . -), got {label!r}",
                f"{path_prefix}{tag}", "name")
        return tag, ""
    return label, label


def parse_node(raw: Any, loc: Location, prefix: str, scope: Scope, ctx: Context, file: Path
               ) -> NodeSpec | None:
    """One node (and its subtree); None when it is too broken to describe."""
    if not ctx.count_node(loc):
        return None
    ctx.depth += 1
    try:
        return _parse_node(raw, loc, prefix, scope, ctx, file)
    finally:
        ctx.depth -= 1


def _parse_node(raw: Any, loc: Location, prefix: str, scope: Scope, ctx: Context, file: Path) -> NodeSpec | None:
    if not isinstance(raw, LocDict):
        what = "a list" if isinstance(raw, list) else repr(raw)
        ctx.add(loc, f"a node must be a mapping 'tag: {{parameters}}', got {what}", prefix.rstrip("/"))
        return None
    if INCLUDE in raw:
        return parse_include(raw, prefix, scope, ctx, file)
    if len(raw) != 1:
        keys = ", ".join(f"'{k}'" for k in raw) or "nothing"
        ctx.add(raw.loc, f"a node must have exactly one tag, got {keys} "
                         "(are the parameters indented under the tag?)", prefix.rstrip("/"))
        return None
    (tag,) = raw
    tag = str(tag)
    body = raw[tag]
    if body is None:
        body = LocDict()
        body.loc = raw.value_loc(tag)
    seg, label = _segment(tag, body, prefix, ctx)
    path = f"{prefix}{seg}"
    if not isinstance(body, LocDict):
        ctx.add(raw.value_loc(tag), f"the parameters of '{tag}' must be a mapping, got {body!r}", path, tag)
        return None
    control = CONTROLS.get(tag)
    if control is not None:
        return _parse_control(tag, body, raw.key_loc(tag), path, label, scope, ctx, file)
    cls = ctx.registry.get(tag)
    if cls is None:
        choices = [*ctx.registry.tags(), *CONTROLS, INCLUDE]
        broken = [p for p in getattr(ctx.registry, "problems", []) if tag in p]
        extra = f"; {broken[0]}" if broken else ""
        ctx.add(raw.key_loc(tag), f"unknown behaviour '{tag}'{did_you_mean(tag, choices)}{extra}", path, tag)
        return None
    hint = {"children": f" ('{tag}' is a behaviour and has no children)",
            "child": f" ('{tag}' is a behaviour and has no child)"}
    values, origins = check_params(cls.param_map(), body, RESERVED_PARAMS, tag, path, scope, ctx, hint,
                                   raw.key_loc(tag))
    return NodeSpec(tag, "behaviour", path, raw.key_loc(tag), values, origins, label=label)


def _parse_control(tag: str, body: LocDict, loc: Location, path: str, label: str, scope: Scope,
                   ctx: Context, file: Path) -> NodeSpec | None:
    control = CONTROLS[tag]
    composite = control.kind == "composite"
    own, other = ("children", "child") if composite else ("child", "children")
    hint = {other: (f" ('{tag}' takes 'children:', a list of nodes)" if composite
                    else f" ('{tag}' decorates exactly one node: use 'child:')")}
    if tag in ("sequence", "selector"):
        hint["missing:memory"] = (f"'{tag}' needs an explicit 'memory: true' (resume at the running child) "
                                  "or 'memory: false' (re-tick from the first child every tick)")
    if tag == "parallel":
        hint["missing:policy"] = "'parallel' needs 'policy: success_on_all' or 'policy: success_on_one'"
    values, origins = check_params(control.param_map(), body, (*RESERVED_PARAMS, own), tag, path, scope,
                                   ctx, hint, loc)
    if tag == "parallel" and values.get("policy") == "success_on_one" and "synchronise" in body:
        ctx.add(body.key_loc("synchronise"), "'synchronise' only applies to policy success_on_all",
                path, "synchronise")
    children: list[NodeSpec] = []
    if composite:
        kids = body.get("children")
        if "children" not in body and "child" in body:
            pass  # reported as an unknown parameter with a hint
        elif "children" not in body:
            ctx.add(loc, f"'{tag}' needs 'children:' (a list of at least one node)",
                    path, "children")
        elif not isinstance(kids, LocList):
            ctx.add(body.value_loc("children"), f"'children' of '{tag}' must be a list of nodes", path,
                    "children")
        elif not kids:
            ctx.add(body.value_loc("children"), f"'{tag}' needs at least one child", path, "children")
        else:
            for i, kid in enumerate(kids):
                node = parse_node(kid, kids.item_loc(i), f"{path}[{i}]/", scope, ctx, file)
                if node is not None:
                    children.append(node)
    else:
        kid = body.get("child")
        if "child" not in body and "children" in body:
            pass  # reported as an unknown parameter with a hint
        elif "child" not in body:
            ctx.add(loc, f"'{tag}' needs 'child:' (exactly one node)", path, "child")
        elif isinstance(kid, list):
            ctx.add(body.value_loc("child"), f"'child' of '{tag}' must be one node, got a list of "
                                             f"{len(kid)}", path, "child")
        else:
            node = parse_node(kid, body.value_loc("child"), f"{path}/", scope, ctx, file)
            if node is not None:
                children.append(node)
    return NodeSpec(tag, control.kind, path, loc, values, origins, tuple(children), label=label)


def subtree_scope(data: LocDict, file_name: str, given: LocDict | None, outer: Scope, ctx: Context,
                  path: str, standalone: bool = False, at: Location | None = None,
                  given_at: Location | None = None) -> Scope:
    """The parameters of an included subtree: its declared values, overridden by `with:` (a null
    entry leaves the declared value; `given_at` is where the `with:` value was written). One
    declared null and not given stays unset: the stages' defaults, reported at `at` (the include)
    where a stage has none."""
    declared = data.get("params") or LocDict()
    name = str(data.get("subtree", ""))
    values: dict[str, Any] = {}
    origins: dict[str, Origin] = {}
    trail: dict[str, tuple[str, ...]] = {}
    unset: dict[str, Unset] = {}
    if not isinstance(declared, LocDict):
        ctx.add(data.value_loc("params"), "'params' of a subtree must be a mapping name: value "
                                         "(null: none of its own)", path, "params")
        declared = LocDict()
    for k, v in declared.items():
        for r in find_refs(v):
            ctx.add(declared.value_loc(k), f"a subtree parameter default cannot refer to '{r}'",
                    path, str(k))
        values[str(k)] = unescape(v)
        origins[str(k)] = Origin(declared.value_loc(k), f"default in {file_name}")
    if given is not None and not isinstance(given, LocDict):
        ctx.add(given_at or loc_of(given), f"'with' must be a mapping of subtree parameters, got "
                                           f"{shown(given)}", path, "with")
        given = None
    for k in given or {}:
        assert given is not None
        if k not in declared:
            known = ", ".join(map(str, declared)) or "none"
            ctx.add(given.key_loc(k), f"subtree '{name}' has no parameter '{k}'{did_you_mean(str(k), declared)}"
                                      f" (its parameters: {known})", path, f"with.{k}")
            continue
        refs: list[str] = []
        loc = given.value_loc(k)
        value = substitute(given[k], outer, ctx, loc, path, f"with.{k}", refs)
        if refs and depth(value) > MAX_DEPTH:
            ctx.add(loc, f"with.{k}: nested deeper than {MAX_DEPTH} levels once its references are "
                         "substituted: refused", path, f"with.{k}")
            value = BROKEN
        whole_ref = len(refs) == 1 and given[k] == f"${refs[0]}"
        head = refs[0].split(".")[0] if whole_ref else ""
        if not whole_ref and any(r.split(".")[0] in outer.unset for r in refs):
            for r in refs:
                if r.split(".")[0] in outer.unset:
                    outer.report_unset(r.split(".")[0], ctx)
            value = BROKEN
        if value is None and head in outer.unset:
            unset[str(k)] = outer.unset[head]
        if value is None and values[str(k)] is not None:
            continue  # null: not set here, the subtree's declared value stands
        values[str(k)] = value
        if whole_ref:
            origins[str(k)] = Origin(outer.origins[head].location, "with:")
            trail[str(k)] = (*outer.trail.get(head, ()), f"${refs[0]} at {loc}")
        else:
            origins[str(k)] = Origin(loc, "with:" + (f" via ${refs[0]}" if refs else ""))
    for k in declared:
        if values.get(str(k)) is None and k not in (given or {}):
            if standalone:
                values[str(k)] = UNSET
            else:
                unset[str(k)] = Unset(f"subtree '{name}' needs parameter '{k}' (give it under 'with:')",
                                      given.loc if given else (at or declared.key_loc(k)), path, f"with.{k}")
    return Scope(values, origins, f"subtree '{name}' parameters", trail=trail, unset=unset)


def check_subtree_keys(data: LocDict, path: str, ctx: Context) -> bool:
    ok = True
    if "subtree" not in data:
        what = "a recipe" if "recipe" in data else "not a subtree"
        ctx.add(data.loc, f"an included file must be a subtree (with 'subtree:' and 'tree:'); this is {what}",
                path, "include")
        return False
    for k in data:
        if k not in SUBTREE_KEYS:
            ctx.add(data.key_loc(k), f"unknown top-level key '{k}' in a subtree{did_you_mean(str(k), SUBTREE_KEYS)}",
                    path, str(k))
    if "tree" not in data:
        ctx.add(data.loc, "a subtree needs 'tree:'", path, "tree")
        ok = False
    return ok


def parse_include(raw: LocDict, prefix: str, scope: Scope, ctx: Context, file: Path) -> NodeSpec | None:
    path = f"{prefix}include"
    for k in raw:
        if k not in (INCLUDE, "with"):
            ctx.add(raw.key_loc(k), f"unknown key '{k}' beside 'include' (an include takes 'include' and "
                                    "'with')", path, str(k))
    target = ctx.find(raw[INCLUDE], file, raw.value_loc(INCLUDE), "include", path, INCLUDE)
    if target is None:
        return None
    if target in ctx.include_stack:
        chain = " -> ".join(ctx.name(p) for p in [*ctx.include_stack[ctx.include_stack.index(target):], target])
        ctx.add(raw.value_loc(INCLUDE), f"include cycle: {chain}", path, INCLUDE)
        return None
    data = ctx.load(target, raw.value_loc(INCLUDE))
    if data is None:
        return None
    if not isinstance(data, LocDict):
        ctx.add(Location(ctx.name(target)), "an included file must be a mapping with 'subtree:' and 'tree:'",
                path, INCLUDE)
        return None
    if not check_subtree_keys(data, path, ctx):
        return None
    name = str(data.get("subtree") or target.stem)
    sub_scope = subtree_scope(data, ctx.name(target), raw.get("with"), scope, ctx, path,
                              at=raw.value_loc(INCLUDE), given_at=raw.value_loc("with"))
    ctx.include_stack.append(target)
    try:
        node = parse_node(data["tree"], data.value_loc("tree"), f"{prefix}{name}/", sub_scope, ctx, target)
    finally:
        ctx.include_stack.pop()
    if node is None:
        return None
    return replace(node, include=ctx.name(target))
