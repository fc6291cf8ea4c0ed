"""params: coercion with units, ranges, choices, poses, lists and grouped dataclasses; dataclass
fields declared with `param` read back as Params (`params_of`) and checked (`check_fields`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import pytest

from vfgrasp_bt.core.errors import ParameterError
from vfgrasp_bt.core.params import REQUIRED, Param, check_fields, coerce, param, params_of, type_name
from vfgrasp_bt.core.types import Pose


@dataclass(frozen=True)
class Pair:
    a: float = param(REQUIRED, "mm", (0, 10), "first")
    b: float = param(1.0, "mm", None, "second")


@dataclass(frozen=True)
class Checked:
    """Every kind of field check_fields looks at, validated on construction."""

    n: int = param(3, "1", (1, 10), "a count")
    mode: str = param("soft", doc="a choice", choices=("soft", "firm"))
    corner_mm: tuple[float, float, float] = param((0.0, 0.0, 0.0), "mm", (-5, 5), "a point")
    tags: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        check_fields(self)


def err(value, p: Param) -> str:
    with pytest.raises(ParameterError) as e:
        p.coerce(value)
    return str(e.value)


def test_numbers_units_and_ranges():
    p = Param("t_s", float, 1.0, "s", (0, 2), "time")
    assert p.coerce("500 ms") == 0.5 and p.coerce(1) == 1.0
    assert err(3, p) == "t_s: 3 s is above the maximum 2 s"
    assert err("1 mm", p) == "t_s: '1 mm' is a length, expected a time in s"
    assert err(True, p) == "t_s: expected a number in s, got True"
    assert err(float("nan"), p) == "t_s: expected a number, got NaN"
    assert err("nan", p) == "t_s: expected a finite number in s, got 'nan'"
    assert Param("n", int, 1).coerce(2.0) == 2
    assert err(2.5, Param("n", int, 1)) == "n: expected an integer, got 2.5"


def test_an_integer_too_large_for_a_float_is_refused_not_an_overflow():
    huge = int("9" * 400)
    assert err(huge, Param("t_s", float, 1.0, "s", (0, 2))) == \
        "t_s: expected a number in s, got a 400-digit integer (too large to hold exactly)"
    assert err(-huge, Param("n", int, 1)) == \
        "n: expected an integer, got a 400-digit integer (too large to hold exactly)"
    assert Param("n", int, 1).coerce(2**53) == 2**53


def test_choices_pose_and_lists():
    assert err("frim", Param("m", str, "soft", choices=("soft", "firm"))) == \
        "m: 'frim' is not one of soft, firm (did you mean 'firm'?)"
    pose = Param("to", Pose)
    assert pose.coerce({"x_mm": 1, "y_mm": "2 cm", "z_mm": 3}) == Pose(1.0, 20.0, 3.0)
    assert err({"x_mm": 1, "y_mm": 2}, pose) == "to: pose is missing z_mm"
    assert err({"x_mm": 1, "y_mm": 2, "z_mm": 3, "r": 1}, pose) == "to.r: unknown pose field 'r'"
    lst = Param("w", list[float], (), "mm")
    assert lst.coerce([1, "2 cm"]) == (1.0, 20.0)


def test_coercion_is_idempotent():
    for p, v in [(Param("w", list[float], (), "mm"), [1, 2]), (Param("to", Pose), {"x_mm": 1, "y_mm": 2, "z_mm": 3}),
                 (Param("g", Pair), {"a": 2}), (Param("t", float, 0.0, "s"), "2 s")]:
        once = p.coerce(v)
        assert p.coerce(once) == once


def test_grouped_dataclass_fields():
    p = Param("g", Pair)
    assert coerce({"a": "5 mm"}, Pair, "g") == Pair(5.0, 1.0)
    assert err({"a": 11}, p) == "g.a: 11 mm is above the maximum 10 mm"
    assert err({"b": 2}, p) == "g: missing field 'a' of Pair"
    assert err({"a": 1, "c": 2}, p) == "g.c: unknown field 'c'"


def test_describe_range():
    assert Param("x", float, 0.0, "mm", (0, 5), "x").describe_range() == "0..5 mm"
    assert Param("x", float, 0.0, "1", (1, None), "x").describe_range() == ">= 1"
    assert Param("m", str, "a", choices=("a", "b")).describe_range() == "a | b"


def test_param_declares_a_field_with_or_without_a_default():
    a, b = dataclasses.fields(Pair)
    assert a.default is dataclasses.MISSING and a.default_factory is dataclasses.MISSING
    assert b.default == 1.0
    assert b.metadata == {"unit": "mm", "range": None, "doc": "second", "choices": None}
    with pytest.raises(TypeError):
        Pair()  # type: ignore[call-arg]
    with pytest.raises(ValueError, match="unknown unit 'furlong'"):
        param(1.0, "furlong", None, "x")


def test_params_of_reads_the_field_declarations_back():
    p = params_of(Pair)
    assert list(p) == ["a", "b"]
    assert p["a"] == Param("a", float, REQUIRED, "mm", (0, 10), "first") and p["a"].required
    assert p["b"] == Param("b", float, 1.0, "mm", None, "second") and not p["b"].required
    c = params_of(Checked)
    assert c["mode"].choices == ("soft", "firm") and c["mode"].describe_range() == "soft | firm"
    assert c["corner_mm"].type == tuple[float, float, float]
    assert c["tags"].default == () and not c["tags"].required  # a default_factory's value


def test_params_of_returns_a_fresh_mapping():
    params_of(Pair).clear()
    assert list(params_of(Pair)) == ["a", "b"]


def test_fixed_length_tuples():
    p = Param("corner", tuple[float, float, float], (0.0, 0.0, 0.0), "mm")
    assert p.coerce([1, "2 cm", 3]) == (1.0, 20.0, 3.0)
    assert err([1, 2], p) == "corner: expected 3 values in mm, got 2"
    assert err(5, p) == "corner: expected a list of float"
    assert Param("t", tuple[float, ...], (), "mm").coerce([1, 2, 3, 4]) == (1.0, 2.0, 3.0, 4.0)
    assert type_name(tuple[float, float, float]) == "list of 3 float"
    assert type_name(tuple[float, ...]) == "list of float"


def test_check_fields_applies_the_coercion_rules_to_constructed_values():
    assert Checked() == Checked(3, "soft", (0.0, 0.0, 0.0))
    for kwargs, message in [
        ({"n": 0}, "n: 0 is below the minimum 1"),
        ({"n": 2.5}, "n: expected an integer, got 2.5"),
        ({"n": True}, "n: expected a number, got True"),
        ({"n": "3"}, "n: expected a number, got '3'"),
        ({"mode": "frim"}, "mode: 'frim' is not one of soft, firm (did you mean 'firm'?)"),
        ({"corner_mm": (0.0, 6.0, 0.0)}, "corner_mm[1]: 6 mm is above the maximum 5 mm"),
        ({"corner_mm": (0.0, 0.0)}, "corner_mm: expected 3 values in mm, got 2"),
    ]:
        with pytest.raises(ParameterError) as e:
            Checked(**kwargs)
        assert str(e.value) == message, kwargs
