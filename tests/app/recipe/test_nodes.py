"""Parsing `tree:` into NodeSpecs: node paths, arity, parameters, includes, and the problems
(with file:line:column, node path and key) for each kind of mistake."""

from __future__ import annotations

from pathlib import Path

import pytest

from vfgrasp_bt.app.recipe.context import Context
from vfgrasp_bt.app.recipe.nodes import locate, parse_node
from vfgrasp_bt.app.recipe.refs import Scope
from vfgrasp_bt.app.recipe.spec import NodeSpec, Origin
from vfgrasp_bt.core.errors import Location
from vfgrasp_bt.core.yamlsafe import load_text


def parse(text: str, reg, root: Path | None = None, params: dict | None = None):
    """Parse `tree:` of `text` (file r.yaml); returns (node, ['line:col path key: message'])."""
    root = root or Path(".")
    data = load_text(text, "r.yaml")
    ctx = Context(reg, [root])
    values = params or {}
    scope = Scope(values, {k: Origin(Location("r.yaml", 1, 1)) for k in values}, "recipe params")
    node = parse_node(data["tree"], data.value_loc("tree"), "tree/", scope, ctx, root / "r.yaml")
    got = [f"{p.location.line}:{p.location.column} {p.node_path} {p.key}: {p.message}" for p in ctx.problems]
    return node, got


def test_paths_name_each_node_with_child_indices_and_labels(reg):
    node, got = parse("""\
tree:
  sequence:
    memory: true
    children:
      - capture: {}
      - retry:
          attempts: 2
          child: {grip: {name: soft-grip}}
""", reg)
    assert got == []
    assert [n.path for n in node.walk()] == ["tree/sequence", "tree/sequence[0]/capture",
                                             "tree/sequence[1]/retry", "tree/sequence[1]/retry/soft-grip"]
    grip = list(node.walk())[-1]
    assert isinstance(grip, NodeSpec) and grip.kind == "behaviour" and grip.label == "soft-grip"
    assert grip.name == "sequence[1]/retry/soft-grip"
    assert grip.location == Location("r.yaml", 8, 19)
    assert grip.params["speed"] == 0.25 and grip.origins["speed"] == Origin(None, "default")
    assert node.kind == "composite" and node.children[1].kind == "decorator"


def test_given_values_are_coerced_and_remember_where_they_were_written(reg):
    node, got = parse("tree:\n  grip: {speed: 1, mode: firm}\n", reg)
    assert got == []
    assert node.params["speed"] == 1.0 and isinstance(node.params["speed"], float)
    assert node.origins["mode"].location == Location("r.yaml", 2, 26)


def test_reference_values_note_the_reference(reg):
    node, got = parse("tree:\n  grip: {speed: $s}\n", reg, params={"s": 0.5})
    assert got == []
    assert node.params["speed"] == 0.5
    assert node.origins["speed"] == Origin(Location("r.yaml", 1, 1), "via $s at r.yaml:2:17")


# a tree with one kind of mistake, and every problem reported for it
MISTAKES = [
    pytest.param("tree:\n  sequence:\n    memory: true\n    children:\n      - grpi: {}\n",
                 ["5:9 tree/sequence[0]/grpi grpi: unknown behaviour 'grpi' (did you mean 'grip'?)"],
                 id="unknown-behaviour-suggests-the-near-miss"),
    pytest.param("tree:\n  grip:\n    sped: 1\n",
                 ["3:5 tree/grip sped: unknown parameter 'sped' for 'grip' (did you mean 'speed'?)"],
                 id="unknown-parameter-points-at-the-key"),
    pytest.param("tree:\n  grip:\n    speed: 9\n",
                 ["3:12 tree/grip speed: speed: 9 1/s is above the maximum 2 1/s"],
                 id="out-of-range-points-at-the-value"),
    pytest.param("tree:\n  grip:\n    thresholds: {ifg1: 1, ifg5: 2}\n",
                 ["3:27 tree/grip thresholds.ifg5: thresholds.ifg5: unknown field 'ifg5' (did you mean 'ifg4'?)"],
                 id="bad-nested-field-points-inside-the-mapping"),
    pytest.param("tree:\n  grip: {}\n  capture: {}\n",
                 ["2:3 tree : a node must have exactly one tag, got 'grip', 'capture' "
                  "(are the parameters indented under the tag?)"],
                 id="a-node-has-one-tag"),
    pytest.param("tree: [grip]\n",
                 ["1:7 tree : a node must be a mapping 'tag: {parameters}', got a list"],
                 id="a-node-is-a-mapping-not-a-list"),
    pytest.param("tree: grip\n",
                 ["1:7 tree : a node must be a mapping 'tag: {parameters}', got 'grip'"],
                 id="a-node-is-a-mapping-not-a-string"),
    pytest.param("tree:\n  grip: fast\n",
                 ["2:9 tree/grip grip: the parameters of 'grip' must be a mapping, got 'fast'"],
                 id="parameters-must-be-a-mapping"),
    pytest.param("tree:\n  grip: {children: []}\n",
                 ["2:10 tree/grip children: unknown parameter 'children' for 'grip' "
                  "('grip' is a behaviour and has no children)"],
                 id="behaviours-have-no-children"),
    pytest.param("tree:\n  sequence: {}\n",
                 ["2:3 tree/sequence memory: 'sequence' needs an explicit 'memory: true' (resume at the running "
                  "child) or 'memory: false' (re-tick from the first child every tick)",
                  "2:3 tree/sequence children: 'sequence' needs 'children:' (a list of at least one node)"],
                 id="composites-need-memory-and-children"),
    pytest.param("tree:\n  selector: {memory: true, children: []}\n",
                 ["2:38 tree/selector children: 'selector' needs at least one child"],
                 id="empty-children"),
    pytest.param("tree:\n  selector: {memory: true, children: {grip: {}}}\n",
                 ["2:38 tree/selector children: 'children' of 'selector' must be a list of nodes"],
                 id="children-not-a-list"),
    pytest.param("tree:\n  parallel: {policy: success_on_all, child: {grip: {}}}\n",
                 ["2:38 tree/parallel child: unknown parameter 'child' for 'parallel' "
                  "('parallel' takes 'children:', a list of nodes)"],
                 id="composite-given-child-gets-a-hint"),
    pytest.param("tree:\n  parallel: {children: [{grip: {}}]}\n",
                 ["2:3 tree/parallel policy: 'parallel' needs 'policy: success_on_all' or "
                  "'policy: success_on_one'"],
                 id="parallel-needs-a-policy"),
    pytest.param("tree:\n  parallel: {policy: success_on_one, synchronise: true, children: [{grip: {}}]}\n",
                 ["2:38 tree/parallel synchronise: 'synchronise' only applies to policy success_on_all"],
                 id="synchronise-only-with-success-on-all"),
    pytest.param("tree:\n  inverter: {}\n",
                 ["2:3 tree/inverter child: 'inverter' needs 'child:' (exactly one node)"],
                 id="decorator-without-a-child"),
    pytest.param("tree:\n  inverter: {child: [{grip: {}}, {capture: {}}]}\n",
                 ["2:21 tree/inverter child: 'child' of 'inverter' must be one node, got a list of 2"],
                 id="decorator-given-a-list"),
    pytest.param("tree:\n  inverter: {children: [{grip: {}}]}\n",
                 ["2:14 tree/inverter children: unknown parameter 'children' for 'inverter' "
                  "('inverter' decorates exactly one node: use 'child:')"],
                 id="decorator-given-children"),
    pytest.param("tree:\n  retry: {child: {grip: {}}}\n",
                 ["2:3 tree/retry attempts: missing required parameter 'attempts' for 'retry' "
                  "(runs in all, the first included)"],
                 id="missing-required-parameter-names-its-doc"),
    pytest.param("""\
tree:
  sequence:
    memory: true
    children:
      - capture: {}
      - timeout:
          duration_s: 1
          child:
            selector:
              memory: false
              children: [{detect: {attempts: 0}}]
""", ["11:46 tree/sequence[1]/timeout/selector[0]/detect attempts: attempts: 0 is below the minimum 1"],
                 id="problems-deep-in-the-tree-carry-the-full-path"),
]


@pytest.mark.parametrize(("text", "problems"), MISTAKES)
def test_each_mistake_is_reported_where_it_was_written(reg, text, problems):
    _, got = parse(text, reg)
    assert got == problems


def test_a_bare_tag_takes_the_defaults(reg):
    node, got = parse("tree:\n  capture:\n", reg)
    assert got == [] and node.tag == "capture" and node.params == {}


def test_node_names_must_be_words(reg):
    node, got = parse("tree:\n  grip: {name: 'two words'}\n", reg)
    assert got == ["2:16 tree/grip name: node name must be a word (letters, digits, _ . -), got 'two words'"]
    assert node.path == "tree/grip" and node.label == ""


def test_every_problem_is_reported_in_one_pass(reg):
    _, got = parse("""\
tree:
  sequence:
    memory: true
    children:
      - grip: {sped: 1}
      - nope: {}
      - inverter: {}
""", reg)
    assert [g.split(" ")[0] for g in got] == ["5:16", "6:9", "7:9"]


def test_include_inlines_the_subtree_under_its_name(reg, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub.yaml").write_text("subtree: prep\nparams: {n: 2}\ntree:\n  detect: {attempts: $n}\n")
    node, got = parse("tree:\n  sequence:\n    memory: true\n    children:\n      - include: sub.yaml\n"
                      "        with: {n: 4}\n", reg, root=tmp_path)
    assert got == []
    (detect,) = node.children
    assert detect.path == "tree/sequence[0]/prep/detect"
    assert detect.include == "sub.yaml" and detect.params["attempts"] == 4


def test_include_problems(reg, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub.yaml").write_text("subtree: prep\nparams: {n: null}\ntree:\n  go: {to: $n}\n")
    (tmp_path / "rec.yaml").write_text("recipe: x\ntree: {grip: {}}\n")
    _, got = parse("tree:\n  include: sub.yaml\n  with: {m: 1}\n  extra: 2\n", reg, root=tmp_path)
    assert got == [
        "4:3 tree/include extra: unknown key 'extra' beside 'include' (an include takes 'include' and 'with')",
        "3:10 tree/include with.m: subtree 'prep' has no parameter 'm' (its parameters: n)",
        "3:9 tree/include with.n: subtree 'prep' needs parameter 'n' (give it under 'with:')"]
    _, got = parse("tree:\n  include: rec.yaml\n", reg, root=tmp_path)
    assert got == ["1:1 tree/include include: an included file must be a subtree (with 'subtree:' and "
                   "'tree:'); this is a recipe"]


def test_include_cycle_is_named(reg, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.yaml").write_text("subtree: a\ntree: {include: b.yaml}\n")
    (tmp_path / "b.yaml").write_text("subtree: b\ntree: {include: a.yaml}\n")
    _, got = parse("tree:\n  include: a.yaml\n", reg, root=tmp_path)
    assert got == ["2:17 tree/a/b/include include: include cycle: a.yaml -> b.yaml -> a.yaml"]


def test_locate_follows_keys_and_indices():
    data = load_text("a:\n  b: [1, {c: 2}]\n", "f.yaml")
    fallback = Location("f.yaml")
    assert locate(data, ".a.b[1].c", fallback) == Location("f.yaml", 2, 14)
    assert locate(data, ".a.b[1].c", fallback, unknown=True) == Location("f.yaml", 2, 11)
    assert locate(data, ".a.zz", fallback) == data.value_loc("a")
    assert locate(data, "", fallback) == fallback


def test_a_null_reference_leaves_the_parameter_to_its_declaration(reg):
    node, got = parse("tree:\n  grip: {speed: $s, mode: null}\n", reg, params={"s": None})
    assert got == []
    assert node.params["speed"] == 0.25 and node.params["mode"] == "soft"
    assert node.origins["speed"] == Origin(None, "(null at r.yaml:1:1 via $s at r.yaml:2:17)")
    assert str(node.origins["mode"]) == "default (null at r.yaml:2:27)"


def test_a_null_for_a_parameter_without_default_is_refused(reg):
    _, got = parse("tree:\n  sequence:\n    memory: true\n    children: [go: {to: $spot}, go: {to: null}]\n",
                   reg, params={"spot": None})
    assert got == [
        "4:25 tree/sequence[0]/go to: missing required parameter 'to' for 'go' ($spot is null at r.yaml:1:1)",
        "4:42 tree/sequence[1]/go to: missing required parameter 'to' for 'go' (it is null)"]


def sub_tree(tmp_path: Path, params: str, tree: str) -> None:
    (tmp_path / "sub.yaml").write_text(f"subtree: prep\nparams: {params}\ntree:\n{tree}")


def test_a_subtree_parameter_not_given_takes_the_stages_default(reg, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sub_tree(tmp_path, "{n: null, s: null}", "  grip: {speed: $s, force_n: 2}\n")
    node, got = parse("tree:\n  include: sub.yaml\n  with: {n: 3}\n", reg, root=tmp_path)
    assert got == []
    assert node.params["speed"] == 0.25 and node.origins["speed"].location is None
    assert str(node.origins["speed"]) == "default (null at sub.yaml:2:22 via $s at sub.yaml:4:17)"


def test_a_stage_needing_an_unset_subtree_parameter_is_reported_once_at_the_include(reg, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sub_tree(tmp_path, "{to: null}",
             "  sequence:\n    memory: true\n    children: [go: {to: $to}, go: {to: $to}]\n")
    _, got = parse("tree:\n  include: sub.yaml\n", reg, root=tmp_path)
    assert got == ["2:12 tree/include with.to: subtree 'prep' needs parameter 'to' (give it under 'with:')"]


def test_a_null_with_entry_keeps_the_subtrees_declared_value(reg, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sub_tree(tmp_path, "{s: 0.5}", "  grip: {speed: $s}\n")
    node, got = parse("tree:\n  include: sub.yaml\n  with: {s: $speed}\n", reg, root=tmp_path,
                      params={"speed": None})
    assert got == []
    assert node.params["speed"] == 0.5
    assert node.origins["speed"] == Origin(Location("sub.yaml", 2, 13), "via $s at sub.yaml:4:17")


def test_a_value_passed_through_with_keeps_where_it_was_set_and_the_hops(reg, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "inner.yaml").write_text("subtree: inner\nparams: {v: null}\ntree:\n  grip: {speed: $v}\n")
    sub_tree(tmp_path, "{s: null}", "  include: inner.yaml\n  with: {v: $s}\n")
    node, got = parse("tree:\n  include: sub.yaml\n  with: {s: $speed}\n", reg, root=tmp_path,
                      params={"speed": 0.7})
    assert got == []
    assert node.params["speed"] == 0.7
    assert node.origins["speed"] == Origin(Location("r.yaml", 1, 1), "via $speed at r.yaml:3:13 -> "
                                                                     "$s at sub.yaml:5:13 -> $v at inner.yaml:4:17")


def test_an_unset_parameter_passed_on_is_reported_at_the_outer_include(reg, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "inner.yaml").write_text("subtree: inner\nparams: {to: null}\ntree:\n  go: {to: $to}\n")
    sub_tree(tmp_path, "{to: null}", "  include: inner.yaml\n  with: {to: $to}\n")
    _, got = parse("tree:\n  include: sub.yaml\n", reg, root=tmp_path)
    assert got == ["2:12 tree/include with.to: subtree 'prep' needs parameter 'to' (give it under 'with:')"]


def test_an_unset_parameter_inside_a_value_is_reported_at_the_include(reg, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sub_tree(tmp_path, "{z: null, p: null}", "  sequence:\n    memory: true\n    children:\n"
                                             "      - go: {to: {x_mm: 1, y_mm: 2, z_mm: $z}}\n"
                                             "      - grip: {speed: $p.speed}\n")
    _, got = parse("tree:\n  include: sub.yaml\n", reg, root=tmp_path)
    assert got == ["2:12 tree/include with.z: subtree 'prep' needs parameter 'z' (give it under 'with:')",
                   "2:12 tree/include with.p: subtree 'prep' needs parameter 'p' (give it under 'with:')"]
