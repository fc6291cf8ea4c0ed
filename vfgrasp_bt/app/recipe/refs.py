"""`$name` references: a recipe's `params:` (or an included subtree's declared parameters) used in
node parameters. `$name.field` reaches into a mapping; `$$text` is a literal `$text`.

Substitution keeps the YAML positions of the referenced value, so a wrong value is reported where
it was written (the `params:` entry), with a note naming the reference.

A null value means "not set here": the next level decides (see `nodes.check_params`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from vfgrasp_bt.app.recipe.context import BROKEN, Context
from vfgrasp_bt.app.recipe.spec import Origin
from vfgrasp_bt.core.errors import Location, did_you_mean
from vfgrasp_bt.core.yamlsafe import LocDict, LocList


@dataclass(frozen=True)
class Unset:
    """A subtree parameter declared null that its include did not give: what to report where, should
    a stage parameter without a default need it."""

    message: str
    location: Location
    node_path: str
    key: str


@dataclass
class Scope:
    """The parameters `$name` can refer to at one place in the tree."""

    values: dict[str, Any]
    origins: dict[str, Origin]
    where: str  # "recipe params", "subtree 'prepare' parameters"
    used: set[str] = field(default_factory=set)
    # the `with:` hops a value took to get here ("$x at trees/base/visual_grasp.yaml:30:12"), outermost first
    trail: dict[str, tuple[str, ...]] = field(default_factory=dict)
    unset: dict[str, Unset] = field(default_factory=dict)

    def report_unset(self, name: str, ctx: Context) -> None:
        """Report, once however many stages need it, that the unset subtree parameter `name` is needed."""
        u = self.unset[name]
        if not any(p.location == u.location and p.message == u.message for p in ctx.problems):
            ctx.add(u.location, u.message, u.node_path, u.key)


def is_ref(value: Any) -> bool:
    return isinstance(value, str) and value.startswith("$") and not value.startswith("$$")


def copy_dict(src: LocDict, values: dict[Any, Any]) -> LocDict:
    out = LocDict(values)
    out.loc, out.key_locs, out.value_locs = src.loc, dict(src.key_locs), dict(src.value_locs)
    return out


def copy_list(src: LocList, values: list[Any]) -> LocList:
    out = LocList(values)
    out.loc, out.item_locs = src.loc, list(src.item_locs)
    return out


def substitute(value: Any, scope: Scope, ctx: Context, loc: Location, node_path: str, key: str,
               refs: list[str]) -> Any:
    """`value` with every `$name` replaced by the scope's value; names used go into `refs`.
    Unknown names are reported and become BROKEN."""
    if isinstance(value, str):
        if value.startswith("$$"):
            return value[1:]
        if is_ref(value):
            return _lookup(value, scope, ctx, loc, node_path, key, refs)
        return value
    if isinstance(value, LocDict):
        return copy_dict(value, {k: substitute(v, scope, ctx, value.value_loc(k), node_path,
                                               f"{key}.{k}", refs) for k, v in value.items()})
    if isinstance(value, LocList):
        return copy_list(value, [substitute(v, scope, ctx, value.item_loc(i), node_path, f"{key}[{i}]", refs)
                                 for i, v in enumerate(value)])
    return value


def _lookup(text: str, scope: Scope, ctx: Context, loc: Location, node_path: str, key: str,
            refs: list[str]) -> Any:
    ref = text[1:]
    head, *rest = ref.split(".")
    if head not in scope.values:
        known = ", ".join(sorted(scope.values)) or "none"
        ctx.add(loc, f"unknown parameter reference '{text}'{did_you_mean(head, scope.values)} "
                     f"({scope.where}: {known})", node_path, key)
        return BROKEN
    scope.used.add(head)
    if rest and head in scope.unset:
        scope.report_unset(head, ctx)
        return BROKEN
    value = scope.values[head]
    for i, part in enumerate(rest):
        if not isinstance(value, dict) or part not in value:
            have = f" (it has {', '.join(map(str, value))})" if isinstance(value, dict) else ""
            ctx.add(loc, f"'{text}': '${'.'.join([head, *rest[:i]])}' has no field '{part}'"
                         f"{did_you_mean(part, value) if isinstance(value, dict) else ''}{have}",
                    node_path, key)
            return BROKEN
        value = value[part]
    refs.append(ref)
    return value


def depth(value: Any) -> int:
    """Levels of mappings and lists in `value` (0 for a scalar), counted without recursion."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, (dict, list)):
            deepest = max(deepest, d + 1)
            stack.extend((x, d + 1) for x in (v.values() if isinstance(v, dict) else v))
    return deepest


def find_refs(value: Any) -> list[str]:
    """Every `$name` inside a raw value (to refuse references where none are allowed)."""
    if is_ref(value):
        return [value]
    if isinstance(value, dict):
        return [r for v in value.values() for r in find_refs(v)]
    if isinstance(value, list):
        return [r for v in value for r in find_refs(v)]
    return []


def unescape(value: Any) -> Any:
    """Turn `$$text` into `$text` in a value where references are not allowed (params defaults)."""
    if isinstance(value, str) and value.startswith("$$"):
        return value[1:]
    if isinstance(value, LocDict):
        return copy_dict(value, {k: unescape(v) for k, v in value.items()})
    if isinstance(value, LocList):
        return copy_list(value, [unescape(v) for v in value])
    return value
