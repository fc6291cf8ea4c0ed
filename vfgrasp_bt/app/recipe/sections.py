"""The recipe's value sections: `limits` (into `Limits`), `perception` (into `PerceptionSettings`),
`params` and `object` (free mappings).

Every field is checked on its own so all mistakes are reported together, against the declarations
on the dataclasses' fields (`params_of`).
"""

from __future__ import annotations

from typing import Any

from vfgrasp_bt.app.recipe.context import Context
from vfgrasp_bt.app.recipe.nodes import locate
from vfgrasp_bt.app.recipe.refs import find_refs, unescape
from vfgrasp_bt.core.errors import Location, ParameterError, did_you_mean
from vfgrasp_bt.core.limits import Limits
from vfgrasp_bt.core.params import Param, params_of
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.yamlsafe import LocDict


def _fields(section: str, raw: LocDict, decl: dict[str, Param], ctx: Context) -> dict[str, Any]:
    values: dict[str, Any] = {}
    for k, v in raw.items():
        key = f"{section}.{k}"
        if k not in decl:
            ctx.add(raw.key_loc(k), f"unknown {section} key '{k}'{did_you_mean(str(k), decl)}", key=key)
            continue
        if find_refs(v):
            ctx.add(raw.value_loc(k), f"{key}: '$' references are only allowed in tree node parameters",
                    key=key)
            continue
        try:
            values[str(k)] = decl[str(k)].coerce(unescape(v), key)
        except ParameterError as e:
            at = locate(v, e.key[len(key):], raw.value_loc(k), e.message.startswith("unknown"))
            ctx.add(at, f"{e.key}: {e.message}", key=e.key)
    return values


def _mapping(section: str, raw: Any, loc: Location, ctx: Context) -> LocDict | None:
    if raw is None:
        return LocDict()
    if not isinstance(raw, LocDict):
        ctx.add(loc, f"'{section}' must be a mapping, got {raw!r}", key=section)
        return None
    return raw


def build_limits(raw: Any, loc: Location, ctx: Context) -> Limits:
    raw = _mapping("limits", raw, loc, ctx)
    if raw is None:
        return Limits()
    lim = Limits(**_fields("limits", raw, params_of(Limits), ctx))
    if lim.min_closure > lim.max_closure:
        ctx.add(raw.value_loc("min_closure") if "min_closure" in raw else raw.value_loc("max_closure"),
                f"limits.min_closure {lim.min_closure:g} exceeds limits.max_closure {lim.max_closure:g}",
                key="limits.min_closure")
    if any(lo >= hi for lo, hi in zip(lim.workspace_min_mm, lim.workspace_max_mm, strict=True)):
        where = "workspace_min_mm" if "workspace_min_mm" in raw else "workspace_max_mm"
        ctx.add(raw.value_loc(where), "limits.workspace_min_mm must be below workspace_max_mm on every axis",
                key=f"limits.{where}")
    return lim


def build_perception(raw: Any, loc: Location, ctx: Context) -> PerceptionSettings:
    raw = _mapping("perception", raw, loc, ctx)
    if raw is None:
        raw = LocDict()
    values = _fields("perception", raw, params_of(PerceptionSettings), ctx)
    try:
        return PerceptionSettings(**values)
    except ParameterError as e:  # a rule across fields (depth_max_mm above depth_min_mm)
        at = raw.value_loc(e.key) if e.key in raw else raw.loc
        ctx.add(at, f"perception.{e.key}: {e.message}", key=f"perception.{e.key}")
    return PerceptionSettings()


def build_free(section: str, raw: Any, loc: Location, ctx: Context, refs_allowed: bool = False) -> LocDict:
    """`params` / `object`: any mapping; `$` references are refused (they have nothing to refer to)."""
    out = _mapping(section, raw, loc, ctx)
    if out is None:
        return LocDict()
    if not refs_allowed:
        for k, v in out.items():
            for r in find_refs(v):
                ctx.add(out.value_loc(k), f"{section}.{k}: '{r}': a {section} value cannot refer to another "
                                          "parameter (write '$$' for a literal '$')", key=f"{section}.{k}")
    return unescape(out)
