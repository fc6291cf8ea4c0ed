"""The recipe's value sections: `limits` (into `types.Limits`), `perception` (into
`perception.settings.PerceptionSettings`), `params` and `object` (free mappings).

Every field is checked on its own so all mistakes are reported together; units and ranges of the
limits are declared here (types.Limits is a plain dataclass), a test keeps the two in step.
"""

from __future__ import annotations

import dataclasses
import importlib
import typing
from typing import Any

from vfgrasp_bt.app.recipe.context import Context
from vfgrasp_bt.app.recipe.nodes import locate
from vfgrasp_bt.app.recipe.refs import find_refs, unescape
from vfgrasp_bt.core.errors import Location, ParameterError, did_you_mean
from vfgrasp_bt.core.params import Param
from vfgrasp_bt.core.types import Limits
from vfgrasp_bt.core.yamlsafe import LocDict

LIMIT_PARAMS: dict[str, Param] = {p.name: p for p in (
    Param("max_closure", float, 1.0, "1", (0.0, 1.0), "largest finger closure commanded (0 open, 1 closed)"),
    Param("min_closure", float, 0.0, "1", (0.0, 1.0), "smallest finger closure commanded"),
    Param("max_current_ma", float, 1000.0, "mA", (0.0, 5000.0), "largest motor current (grip force)"),
    Param("max_closure_speed_per_s", float, 2.0, "1/s", (0.0, 100.0),
          "fastest change of closure, in closure per second"),
    Param("max_arm_speed_mm_s", float, 300.0, "mm/s", (0.0, 2000.0), "fastest arm speed"),
    Param("max_arm_accel_mm_s2", float, 5000.0, "mm/s^2", (0.0, 50000.0),
          "largest arm acceleration (a move without one uses the arm's default)"),
    Param("workspace_min_mm", list[float], (-500.0, -500.0, 0.0), "mm", None,
          "lowest x, y, z the arm may be sent to"),
    Param("workspace_max_mm", list[float], (500.0, 500.0, 400.0), "mm", None,
          "highest x, y, z the arm may be sent to"),
)}

PERCEPTION_MODULE = "vfgrasp_bt.core.perception.settings"


def perception_class() -> type | None:
    """`PerceptionSettings`, or None while that module is not there (the section is then kept
    as an unchecked mapping)."""
    try:
        return getattr(importlib.import_module(PERCEPTION_MODULE), "PerceptionSettings", None)
    except ImportError:
        return None


def perception_params(cls: type) -> dict[str, Param]:
    hints = typing.get_type_hints(cls)
    out = {}
    for f in dataclasses.fields(cls):
        md = f.metadata
        default = f.default if f.default is not dataclasses.MISSING else None
        out[f.name] = Param(f.name, hints[f.name], default, md.get("unit", ""), md.get("range"),
                            md.get("doc", ""), md.get("choices"))
    return out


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
    values = _fields("limits", raw, LIMIT_PARAMS, ctx)
    for k in ("workspace_min_mm", "workspace_max_mm"):
        if k in values and len(values[k]) != 3:
            ctx.add(raw.value_loc(k), f"limits.{k}: expected 3 values (x, y, z in mm), got {len(values[k])}",
                    key=f"limits.{k}")
            del values[k]
    lim = Limits(**values)
    if lim.min_closure > lim.max_closure:
        ctx.add(raw.value_loc("min_closure") if "min_closure" in raw else raw.value_loc("max_closure"),
                f"limits.min_closure {lim.min_closure:g} exceeds limits.max_closure {lim.max_closure:g}",
                key="limits.min_closure")
    if any(lo >= hi for lo, hi in zip(lim.workspace_min_mm, lim.workspace_max_mm, strict=True)):
        where = "workspace_min_mm" if "workspace_min_mm" in raw else "workspace_max_mm"
        ctx.add(raw.value_loc(where), "limits.workspace_min_mm must be below workspace_max_mm on every axis",
                key=f"limits.{where}")
    return lim


def build_perception(raw: Any, loc: Location, ctx: Context) -> Any:
    raw = _mapping("perception", raw, loc, ctx)
    if raw is None:
        raw = LocDict()
    cls = perception_class()
    if cls is None:
        return dict(raw)
    values = _fields("perception", raw, perception_params(cls), ctx)
    try:
        return cls(**values)
    except ParameterError as e:
        at = raw.value_loc(e.key) if e.key in raw else raw.loc
        ctx.add(at, f"perception.{e.key}: {e.message}", key=f"perception.{e.key}")
    except (TypeError, ValueError) as e:
        ctx.add(raw.loc, f"perception: {e}", key="perception")
    try:
        return cls()
    except Exception:  # noqa: BLE001 - defaults of a module being written elsewhere
        return dict(raw)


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
