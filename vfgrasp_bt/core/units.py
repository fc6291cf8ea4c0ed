"""Units: every parameter declares one; recipe values may be plain numbers in that unit or
quantity strings such as "500 ms" that are converted to it, and a wrong dimension is an error.
"""

from __future__ import annotations

import math
import re

from vfgrasp_bt.core.errors import ParameterError

# unit -> (dimension, factor to the dimension's base unit)
_UNITS: dict[str, tuple[str, float]] = {
    "m": ("length", 1.0), "cm": ("length", 1e-2), "mm": ("length", 1e-3), "um": ("length", 1e-6),
    "s": ("time", 1.0), "ms": ("time", 1e-3), "us": ("time", 1e-6), "min": ("time", 60.0),
    "N": ("force", 1.0), "mN": ("force", 1e-3),
    "A": ("current", 1.0), "mA": ("current", 1e-3),
    "deg": ("angle", 1.0), "rad": ("angle", 57.29577951308232),
    "m/s": ("speed", 1.0), "mm/s": ("speed", 1e-3), "cm/s": ("speed", 1e-2),
    "m/s^2": ("acceleration", 1.0), "mm/s^2": ("acceleration", 1e-3),
    "px": ("pixels", 1.0), "px^2": ("pixels^2", 1.0),
    "Pa": ("pressure", 1.0), "kPa": ("pressure", 1e3), "MPa": ("pressure", 1e6),
    "N/mm": ("stiffness", 1e3), "N/m": ("stiffness", 1.0),
    "g": ("mass", 1e-3), "kg": ("mass", 1.0),
    "g/cm^3": ("density", 1e3), "kg/m^3": ("density", 1.0),
    "1/s": ("rate", 1.0), "Hz": ("rate", 1.0),
    "C": ("temperature", 1.0),
    "1": ("ratio", 1.0), "%": ("ratio", 1e-2),
}

_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z%/^0-9]+)\s*$")


def dimension(unit: str) -> str:
    try:
        return _UNITS[unit][0]
    except KeyError:
        raise ValueError(f"unknown unit '{unit}'") from None


def known(unit: str) -> bool:
    return unit in _UNITS


def convert(value: float, from_unit: str, to_unit: str) -> float:
    d_from, f_from = _UNITS[from_unit]
    d_to, f_to = _UNITS[to_unit]
    if d_from != d_to:
        raise ParameterError("", f"unit {from_unit} ({d_from}) cannot be converted to {to_unit} ({d_to})")
    return value * f_from / f_to


def parse_quantity(text: str, unit: str, key: str = "") -> float:
    """'500 ms' with unit 's' -> 0.5. A bare number string is taken in `unit`."""
    try:
        # A bare number first: the quantity pattern would split '500' into 50 and the unit '0'.
        bare = float(text)
    except ValueError:
        pass
    else:
        if not math.isfinite(bare):
            raise ParameterError(key, f"expected a finite number in {unit or 'no unit'}, got '{text}'")
        return bare
    m = _QUANTITY.match(text)
    if not m:
        raise ParameterError(key, f"expected a number in {unit or 'no unit'}, got '{text}'")
    number, given = float(m.group(1)), m.group(2)
    if not math.isfinite(number):
        raise ParameterError(key, f"expected a finite number in {unit or 'no unit'}, got '{text}'")
    if given not in _UNITS:
        raise ParameterError(key, f"unknown unit '{given}' in '{text}' (expected {unit})")
    if not unit or unit not in _UNITS:
        raise ParameterError(key, f"'{text}' has a unit but this value takes a plain number")
    if _UNITS[given][0] != _UNITS[unit][0]:
        raise ParameterError(
            key, f"'{text}' is a {_UNITS[given][0]}, expected a {_UNITS[unit][0]} in {unit}")
    return convert(number, given, unit)
