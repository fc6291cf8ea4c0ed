"""The parameter schema: every declared value (a behaviour's parameter, a recipe limit, a
perception setting) is a `Param` (type, default, unit, range, doc, choices), and recipe values are
coerced to it by one set of rules.

Behaviours list `Param`s; dataclasses (`Limits`, `PerceptionSettings`, `IfGThresholds`) declare
their fields with `param(...)` and `params_of` reads them back as `Param`s, so each default is
stated once, on its field. Supported types: float, int, bool, str (optionally with `choices`),
`Pose`, `list[...]` and `tuple[...]` of those (`tuple[float, float, float]` has a fixed length),
and such dataclasses as grouped values (the squeeze thresholds).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from vfgrasp_bt.core import units
from vfgrasp_bt.core.errors import ParameterError, did_you_mean
from vfgrasp_bt.core.types import Pose


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()

POSE_FIELDS = {"x_mm": "mm", "y_mm": "mm", "z_mm": "mm", "r_deg": "deg"}


def type_name(tp: Any) -> str:
    if tp is Pose:
        return "pose"
    origin = typing.get_origin(tp)
    if origin is list:
        return f"list of {type_name(typing.get_args(tp)[0])}"
    if origin is tuple:
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"list of {type_name(args[0])}"
        return f"list of {len(args)} {type_name(args[0])}"
    if dataclasses.is_dataclass(tp):
        return tp.__name__
    return getattr(tp, "__name__", str(tp))


@dataclass(frozen=True)
class Param:
    """One declared parameter of a behaviour."""

    name: str
    type: Any
    default: Any = REQUIRED
    unit: str = ""
    range: tuple[float | None, float | None] | None = None
    doc: str = ""
    choices: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if self.unit and not units.known(self.unit):
            raise ValueError(f"parameter {self.name}: unknown unit {self.unit!r}")

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def coerce(self, value: Any, key: str | None = None) -> Any:
        if value is None and self.default is None:
            return None  # an optional parameter left unset (as a resolved recipe writes it: null)
        return coerce(value, self.type, key or self.name, self.unit, self.range, self.choices)

    def describe_range(self) -> str:
        if self.choices:
            return " | ".join(self.choices)
        if not self.range:
            return ""
        lo, hi = self.range
        u = f" {self.unit}" if self.unit and self.unit != "1" else ""
        if lo is not None and hi is not None:
            return f"{lo:g}..{hi:g}{u}"
        if lo is not None:
            return f">= {lo:g}{u}"
        return f"<= {hi:g}{u}"


def _in(unit: str) -> str:
    """' in mm' for a message; nothing for a dimensionless value."""
    return f" in {unit}" if unit and unit != "1" else ""


LARGEST_INTEGER = 2**53
"""Integers beyond this are refused: no parameter needs one, and a float cannot hold it exactly."""


def _number(value: Any, key: str, unit: str, integer: bool) -> float | int:
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > LARGEST_INTEGER:
        raise ParameterError(key, f"expected {'an integer' if integer else f'a number{_in(unit)}'}, got a "
                                  f"{len(str(abs(value)))}-digit integer (too large to hold exactly)")
    if isinstance(value, bool):
        raise ParameterError(key, f"expected a number{_in(unit)}, got {value!r}")
    if isinstance(value, str):
        if integer:
            raise ParameterError(key, f"expected an integer, got '{value}'")
        v = units.parse_quantity(value, unit, key)
        if math.isnan(v):
            raise ParameterError(key, f"expected a number, got '{value}'")
        return v
    if integer:
        if isinstance(value, float) and value.is_integer():
            return int(value)
        if not isinstance(value, int):
            raise ParameterError(key, f"expected an integer, got {value!r}")
        return value
    if not isinstance(value, (int, float)):
        kind = "a mapping" if isinstance(value, Mapping) else "a list" if isinstance(value, list) else \
            type(value).__name__
        raise ParameterError(key, f"expected a number{_in(unit)}, got {kind} {value!r}")
    if math.isnan(value):
        raise ParameterError(key, "expected a number, got NaN")
    return float(value)


def _check_range(v: float, key: str, unit: str, rng: tuple[float | None, float | None] | None) -> None:
    if not rng:
        return
    lo, hi = rng
    u = f" {unit}" if unit and unit != "1" else ""
    if lo is not None and v < lo:
        raise ParameterError(key, f"{v:g}{u} is below the minimum {lo:g}{u}")
    if hi is not None and v > hi:
        raise ParameterError(key, f"{v:g}{u} is above the maximum {hi:g}{u}")


def coerce(value: Any, tp: Any, key: str, unit: str = "", rng: Any = None,
           choices: tuple[str, ...] | None = None) -> Any:
    """Convert a recipe value to `tp`, raising ParameterError naming `key` on any mismatch."""
    if tp is float or tp is int:
        v = _number(value, key, unit, tp is int)
        _check_range(v, key, unit, rng)
        return v
    if tp is bool:
        if not isinstance(value, bool):
            raise ParameterError(key, f"expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ParameterError(key, f"expected text, got {value!r}")
        if choices and value not in choices:
            raise ParameterError(key, f"'{value}' is not one of {', '.join(choices)}"
                                      f"{did_you_mean(value, choices)}")
        return value
    if tp is Pose:
        if isinstance(value, Pose):
            return value
        if not isinstance(value, Mapping):
            raise ParameterError(key, "expected a pose {x_mm, y_mm, z_mm, r_deg}")
        for k in value:
            if k not in POSE_FIELDS:
                raise ParameterError(f"{key}.{k}", f"unknown pose field '{k}'{did_you_mean(str(k), POSE_FIELDS)}")
        missing = [k for k in ("x_mm", "y_mm", "z_mm") if k not in value]
        if missing:
            raise ParameterError(key, f"pose is missing {', '.join(missing)}")
        return Pose(**{k: float(_number(value[k], f"{key}.{k}", u, False))
                       for k, u in POSE_FIELDS.items() if k in value})
    origin = typing.get_origin(tp)
    if origin is list or origin is tuple:
        args = typing.get_args(tp)
        variable = origin is list or (len(args) == 2 and args[1] is Ellipsis)
        inner = args[0]
        if not isinstance(value, (list, tuple)):  # a tuple: an already coerced value
            raise ParameterError(key, f"expected a list of {type_name(inner)}")
        if not variable and len(value) != len(args):
            raise ParameterError(key, f"expected {len(args)} values{_in(unit)}, "
                                      f"got {len(value)}")
        return tuple(coerce(v, inner, f"{key}[{i}]", unit, rng, choices) for i, v in enumerate(value))
    if dataclasses.is_dataclass(tp):
        if isinstance(value, tp):
            return value
        if not isinstance(value, Mapping):
            raise ParameterError(key, f"expected a mapping of {type_name(tp)} fields")
        fields = params_of(tp)
        for k in value:
            if k not in fields:
                raise ParameterError(f"{key}.{k}", f"unknown field '{k}'{did_you_mean(str(k), fields)}")
        out = {name: p.coerce(value[name], f"{key}.{name}") for name, p in fields.items() if name in value}
        missing = [n for n, p in fields.items() if n not in out and p.required]
        if missing:
            raise ParameterError(key, f"missing field{'s' if len(missing) > 1 else ''} "
                                      f"{', '.join(repr(m) for m in missing)} of {type_name(tp)}")
        try:
            return tp(**out)
        except TypeError as e:
            raise ParameterError(key, str(e)) from None
    if tp is dict:
        if not isinstance(value, Mapping):
            raise ParameterError(key, "expected a mapping")
        return dict(value)
    if tp is typing.Any:
        return value
    raise TypeError(f"unsupported parameter type {tp!r} for {key}")


def param(default: Any, unit: str = "", range: tuple[float | None, float | None] | None = None,  # noqa: A002
          doc: str = "", choices: tuple[str, ...] | None = None) -> Any:
    """A dataclass field declared as a parameter (`REQUIRED` for a field without a default);
    `params_of` reads it back as a `Param`."""
    if unit and not units.known(unit):
        raise ValueError(f"unknown unit {unit!r}")
    metadata = {"unit": unit, "range": range, "doc": doc, "choices": choices}
    if default is REQUIRED:
        return dataclasses.field(metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


class FromParams:
    """A dataclass of settings that a stage fills from its parameter values: `from_params(values)`
    takes each field the values hold (the others keep their defaults)."""

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> typing.Self:
        return cls(**{f.name: values[f.name] for f in dataclasses.fields(cls) if f.name in values})  # type: ignore[arg-type]


@functools.cache
def _declared(cls: type) -> tuple[Param, ...]:
    hints = typing.get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            default = REQUIRED
        md = f.metadata
        out.append(Param(f.name, hints[f.name], default, md.get("unit", ""), md.get("range"), md.get("doc", ""),
                         md.get("choices")))
    return tuple(out)


def params_of(cls: type) -> dict[str, Param]:
    """The fields of a dataclass as `Param`s, by name, in declaration order."""
    return {p.name: p for p in _declared(cls)}


def check_fields(obj: Any) -> None:
    """Raise ParameterError naming the field when a value of the dataclass instance `obj` breaks
    its declaration (type, range, choices), by the rules recipe values are coerced by. A number
    field refuses text here: a constructed value is already a number, unit parsing is for recipes."""
    for name, p in params_of(type(obj)).items():
        value = getattr(obj, name)
        if p.type in (int, float) and isinstance(value, str):
            raise ParameterError(name, f"expected a number, got {value!r}")
        p.coerce(value, name)
