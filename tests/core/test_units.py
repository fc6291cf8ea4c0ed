"""units: quantity strings, dimensions and conversion."""

from __future__ import annotations

import pytest

from vfgrasp_bt.core import units
from vfgrasp_bt.core.errors import ParameterError


@pytest.mark.parametrize(("text", "unit", "expected"), [
    ("500 ms", "s", 0.5),
    ("500ms", "s", 0.5),
    ("  2 min ", "s", 120.0),
    ("1e3 ms", "s", 1.0),
    ("1.5e-3 m", "mm", 1.5),
    ("-5 mm", "mm", -5.0),
    (".5 s", "ms", 500.0),
    ("50 %", "1", 0.5),
    ("2 N/mm", "N/m", 2000.0),
    ("300 mm/s", "m/s", 0.3),
    ("2 m/s^2", "mm/s^2", 2000.0),
    ("400 mA", "A", 0.4),
    ("3 kPa", "Pa", 3000.0),
])
def test_quantities_convert_to_the_declared_unit(text, unit, expected):
    assert units.parse_quantity(text, unit, "k") == pytest.approx(expected)


@pytest.mark.parametrize(("text", "unit", "expected"), [
    ("500", "s", 500.0),  # was split into 50 with the unit '0'
    ("0.5", "s", 0.5),
    ("12", "1", 12.0),  # was read as 1 with the unit '2'
    ("11", "1", 11.0),  # was read as 1 '1' -> 1.0
    (" 7 ", "mm", 7.0),
    ("3", "", 3.0),
])
def test_bare_number_strings_are_taken_in_the_unit(text, unit, expected):
    assert units.parse_quantity(text, unit, "k") == expected


def test_wrong_dimension_message():
    with pytest.raises(ParameterError) as e:
        units.parse_quantity("2 kg", "s", "timeout_s")
    assert str(e.value) == "timeout_s: '2 kg' is a mass, expected a time in s"
    assert e.value.key == "timeout_s"


def test_unknown_unit_message():
    with pytest.raises(ParameterError) as e:
        units.parse_quantity("3 parsec", "mm", "lift_mm")
    assert str(e.value) == "lift_mm: unknown unit 'parsec' in '3 parsec' (expected mm)"


def test_unit_on_a_plain_number_value():
    with pytest.raises(ParameterError) as e:
        units.parse_quantity("3 mm", "", "count")
    assert str(e.value) == "count: '3 mm' has a unit but this value takes a plain number"


@pytest.mark.parametrize("text", ["abc", "", "1.2.3", "5 m s"])
def test_not_a_number(text):
    with pytest.raises(ParameterError) as e:
        units.parse_quantity(text, "s", "k")
    assert str(e.value) == f"k: expected a number in s, got '{text}'"


@pytest.mark.parametrize("text", ["nan", "inf", "-inf", "1e999 ms"])
def test_non_finite_refused(text):
    with pytest.raises(ParameterError) as e:
        units.parse_quantity(text, "s", "k")
    assert str(e.value) == f"k: expected a finite number in s, got '{text}'"


def test_convert_and_dimension():
    assert units.convert(90.0, "deg", "rad") == pytest.approx(1.5707963, rel=1e-6)
    assert units.convert(1.0, "rad", "deg") == pytest.approx(57.29578, rel=1e-6)
    assert units.convert(250.0, "g", "kg") == pytest.approx(0.25)
    assert units.dimension("mm/s") == "speed"
    assert units.known("mA") and not units.known("furlong")
    with pytest.raises(ValueError, match="unknown unit 'furlong'"):
        units.dimension("furlong")
    with pytest.raises(ParameterError) as e:
        units.convert(1.0, "mm", "s")
    assert str(e.value) == "unit mm (length) cannot be converted to s (time)"
