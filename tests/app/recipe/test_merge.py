"""`extends:` deep merge: mappings merge key by key, other values replace, history records what
each override replaced (with where it was set)."""

from __future__ import annotations

from vfgrasp_bt.app.recipe.merge import History, deep_merge, leaves
from vfgrasp_bt.app.recipe.spec import Overridden
from vfgrasp_bt.core.errors import Location
from vfgrasp_bt.core.yamlsafe import LocDict, load_text

BASE = """\
limits:
  max_current_ma: 400
  speed: {close: 0.2, open: 0.5}
  tags: [a, b]
  keep: 1
"""
TOP = """\
limits:
  max_current_ma: 300
  speed: {close: 0.3}
  tags: [c]
  extra: true
"""


def merged() -> tuple[LocDict, LocDict, LocDict, History]:
    base = load_text(BASE, "base.yaml")["limits"]
    top = load_text(TOP, "top.yaml")["limits"]
    history: History = {}
    return deep_merge(base, top, "limits", history), base, top, history


def test_mappings_merge_key_by_key_and_lists_replace():
    out, _, _, _ = merged()
    assert out == {"max_current_ma": 300, "speed": {"close": 0.3, "open": 0.5}, "tags": ["c"], "keep": 1,
                   "extra": True}


def test_inputs_are_not_modified():
    _out, base, top, _ = merged()
    assert base["speed"] == {"close": 0.2, "open": 0.5} and base["max_current_ma"] == 400
    assert top["speed"] == {"close": 0.3}


def test_winning_values_keep_the_position_of_the_file_that_set_them():
    out, base, top, _ = merged()
    assert out.value_loc("max_current_ma") == Location("top.yaml", 2, 19)
    assert out.value_loc("keep") == base.value_loc("keep")
    assert out.value_loc("keep").file == "base.yaml"
    assert out["speed"].value_loc("open").file == "base.yaml"
    assert out["speed"].value_loc("close").file == "top.yaml"
    assert out.loc == top.loc


def test_history_records_each_replaced_leaf_with_its_old_position():
    _, base, _, history = merged()
    assert history["limits.max_current_ma"] == [Overridden(400, base.value_loc("max_current_ma"))]
    assert history["limits.speed.close"] == [Overridden(0.2, base["speed"].value_loc("close"))]
    assert history["limits.tags"] == [Overridden(["a", "b"], base.value_loc("tags"))]
    assert "limits.speed.open" not in history and "limits.keep" not in history
    assert "limits.extra" not in history


def test_a_scalar_replacing_a_mapping_records_every_leaf_it_hid():
    base = load_text("p: {a: 1, b: {c: 2}}\n", "b.yaml")
    top = load_text("p: 5\n", "t.yaml")
    history: History = {}
    out = deep_merge(base, top, "params", history)
    assert out == {"p": 5}
    assert sorted(history) == ["params.p.a", "params.p.b.c"]
    assert history["params.p.b.c"][0].value == 2


def test_three_layers_stack_their_history_in_order():
    a, b, c = (load_text(f"x: {v}\n", f"{n}.yaml") for n, v in (("a", 1), ("b", 2), ("c", 3)))
    history: History = {}
    out = deep_merge(deep_merge(a, b, "s", history), c, "s", history)
    assert out == {"x": 3}
    assert [(o.value, o.location.file) for o in history["s.x"]] == [(1, "a.yaml"), (2, "b.yaml")]


def test_leaves_walks_nested_mappings_with_dotted_keys():
    data = load_text("a: {b: 1, c: {d: 2}}\ne: {}\n", "f.yaml")
    got = dict(leaves(data, "s", Location("f.yaml")))
    assert {k: v for k, (v, _) in got.items()} == {"s.a.b": 1, "s.a.c.d": 2, "s.e": {}}
    assert got["s.a.c.d"][1] == data["a"]["c"].value_loc("d")
