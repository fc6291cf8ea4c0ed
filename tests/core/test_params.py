"""params: coercion with units, ranges, choices, poses, lists and grouped dataclasses."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from vfgrasp_bt.core.errors import ParameterError
from vfgrasp_bt.core.params import Param, coerce, field_doc
from vfgrasp_bt.core.types import Pose


@dataclass(frozen=True)
class Pair:
    a: float = field(metadata=field_doc("mm", (0, 10), "first"))
    b: float = field(default=1.0, metadata=field_doc("mm", None, "second"))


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
