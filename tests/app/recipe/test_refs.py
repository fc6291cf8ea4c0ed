"""`$name` references: substitution, `$name.field`, `$$` escapes and unresolved names."""

from __future__ import annotations

from pathlib import Path

from vfgrasp_bt.app.recipe.context import BROKEN, Context
from vfgrasp_bt.app.recipe.refs import Scope, find_refs, is_ref, substitute, unescape
from vfgrasp_bt.app.recipe.spec import Origin
from vfgrasp_bt.core.errors import Location
from vfgrasp_bt.core.yamlsafe import LocDict, LocList, load_text

LOC = Location("r.yaml", 4, 7)


def scope() -> Scope:
    values = {"speed": 0.5, "pose": {"x_mm": 10.0, "y_mm": -3.0}, "mode": "soft"}
    return Scope(values, {k: Origin(Location("r.yaml", 2, 3)) for k in values}, "recipe params")


def ctx(reg) -> Context:
    return Context(reg, [Path(".")])


def sub(value, sc: Scope, c: Context, refs: list[str] | None = None):
    return substitute(value, sc, c, LOC, "tree/grip", "speed", [] if refs is None else refs)


def test_is_ref_tells_references_from_escapes_and_text():
    assert is_ref("$speed")
    assert not is_ref("$$speed")
    assert not is_ref("speed")
    assert not is_ref(3)


def test_whole_value_reference_is_replaced_and_recorded(reg):
    sc, c, refs = scope(), ctx(reg), []
    assert sub("$speed", sc, c, refs) == 0.5
    assert refs == ["speed"]
    assert sc.used == {"speed"}
    assert c.problems == []


def test_field_reference_reaches_into_a_mapping(reg):
    sc, c, refs = scope(), ctx(reg), []
    assert sub("$pose.y_mm", sc, c, refs) == -3.0
    assert refs == ["pose.y_mm"]
    assert sc.used == {"pose"}


def test_double_dollar_is_a_literal_dollar(reg):
    sc, c, refs = scope(), ctx(reg), []
    assert sub("$$speed", sc, c, refs) == "$speed"
    assert refs == [] and sc.used == set() and c.problems == []


def test_plain_text_and_numbers_pass_through(reg):
    sc, c = scope(), ctx(reg)
    assert sub("soft", sc, c) == "soft"
    assert sub(7, sc, c) == 7


def test_references_inside_mappings_and_lists_keep_positions(reg):
    data = load_text("a: {to: $pose, s: [$speed, $$x, 3]}\n", "r.yaml")["a"]
    sc, c, refs = scope(), ctx(reg), []
    out = sub(data, sc, c, refs)
    assert out == {"to": {"x_mm": 10.0, "y_mm": -3.0}, "s": [0.5, "$x", 3]}
    assert isinstance(out, LocDict) and isinstance(out["s"], LocList)
    assert out.value_loc("s") == data.value_loc("s")
    assert out["s"].item_loc(1) == data["s"].item_loc(1)
    assert sorted(refs) == ["pose", "speed"]


def test_unknown_name_is_reported_with_near_miss_and_known_names(reg):
    sc, c = scope(), ctx(reg)
    assert sub("$sped", sc, c) is BROKEN
    (p,) = c.problems
    assert p.message == ("unknown parameter reference '$sped' (did you mean 'speed'?) "
                         "(recipe params: mode, pose, speed)")
    assert (p.location, p.node_path, p.key) == (LOC, "tree/grip", "speed")


def test_unknown_name_in_an_empty_scope_says_none(reg):
    c = ctx(reg)
    assert sub("$x", Scope({}, {}, "subtree 'prep' parameters"), c) is BROKEN
    assert c.problems[0].message == "unknown parameter reference '$x' (subtree 'prep' parameters: none)"


def test_missing_field_names_the_fields_there_are(reg):
    sc, c = scope(), ctx(reg)
    assert sub("$pose.z_mn", sc, c) is BROKEN
    assert c.problems[0].message == "'$pose.z_mn': '$pose' has no field 'z_mn' (it has x_mm, y_mm)"


def test_field_of_a_non_mapping_is_refused(reg):
    sc, c = scope(), ctx(reg)
    assert sub("$speed.x", sc, c) is BROKEN
    assert c.problems[0].message == "'$speed.x': '$speed' has no field 'x'"


def test_nested_unknown_key_path_names_the_list_item(reg):
    data = load_text("s: [1, $nope]\n", "r.yaml")
    sc, c = scope(), ctx(reg)
    out = substitute(data, sc, c, LOC, "tree/grip", "p", [])
    assert out["s"][1] is BROKEN
    assert c.problems[0].key == "p.s[1]"
    assert c.problems[0].location == data["s"].item_loc(1)


def test_find_refs_and_unescape():
    raw = load_text("a: $x\nb: [$$y, $z]\nc: {d: $w}\n", "r.yaml")
    assert find_refs(raw) == ["$x", "$z", "$w"]
    assert find_refs("$$x") == []
    out = unescape(raw)
    assert out["b"] == ["$y", "$z"]
    assert out["a"] == "$x"
    assert unescape("$$$") == "$$"
