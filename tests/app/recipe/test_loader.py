"""The loader: each failing fixture in bad/ holds one mistake and its expected message
('# expect: line:column node: message', `{trees}` standing for the built-in trees' folder); good
recipes load with values, units and provenance."""

from __future__ import annotations

from pathlib import Path

import pytest

from vfgrasp_bt.app.recipe.loader import load_recipe, validate_file
from vfgrasp_bt.app.recipe.paths import trees_root
from vfgrasp_bt.core.errors import RecipeError
from vfgrasp_bt.core.types import Pose

HERE = Path(__file__).parent
BAD = sorted((HERE / "bad").glob("*.yaml"))


def problems(path: Path | str, reg) -> list[str]:
    with pytest.raises(RecipeError) as e:
        load_recipe(path, registry=reg)
    return [f"{p.location.line}:{p.location.column} {p.node_path + ': ' if p.node_path else ''}{p.message}"
            for p in e.value.problems]


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_each_bad_fixture_gives_exactly_its_message(path: Path, reg, monkeypatch):
    monkeypatch.chdir(HERE)
    expected = [line.removeprefix("# expect: ").replace("{trees}", str(trees_root()))
                for line in path.read_text().splitlines() if line.startswith("# expect: ")]
    assert expected, f"{path.name} has no '# expect:' line"
    assert problems(path.relative_to(HERE), reg) == expected


def test_problem_text_names_file_line_column_and_node(reg, monkeypatch):
    monkeypatch.chdir(HERE)
    with pytest.raises(RecipeError) as e:
        load_recipe("bad/unknown_param.yaml", registry=reg)
    assert str(e.value) == ("bad/unknown_param.yaml:3:10 tree/grip: unknown parameter 'sped' for 'grip' "
                            "(did you mean 'speed'?)")
    assert e.value.problems[0].key == "sped"


def test_all_problems_are_reported_together(reg, write):
    p = write("trees/many.yaml", """\
recipe: many
limits: {max_closure: 2}
tree:
  sequence:
    memory: true
    children:
      - grip: {speed: 5, sped: 1}
      - grpi: {}
      - retry: {child: {scripted: {}}}
""")
    got = problems(p, reg)
    assert [g.split(" ", 1)[0] for g in got] == ["2:23", "7:23", "7:26", "8:9", "9:9"]
    assert "missing required parameter 'attempts' for 'retry'" in got[4]


def test_a_good_recipe_loads_with_units_defaults_and_refs(reg, write):
    write("trees/base/food.yaml",
          "limits: {max_current_ma: 400}\nparams: {spot: {x_mm: 250, y_mm: 0, z_mm: '12 cm'}}\n")
    p = write("trees/ok.yaml", """\
recipe: ok
extends: base/food.yaml
description: A test.
object: {sim: sausage}
limits: {max_closure: 0.85}
params: {speed: 0.5}
tree:
  sequence:
    memory: true
    children:
      - go: {to: $spot}
      - grip: {speed: $speed, wait_s: "500 ms", thresholds: {ifg1: 3}}
      - scripted: {script: "$$literal"}
""")
    r = load_recipe(p, registry=reg)
    assert r.name == "ok" and r.description == "A test." and r.object == {"sim": "sausage"}
    assert (r.limits.max_current_ma, r.limits.max_closure, r.limits.min_closure) == (400.0, 0.85, 0.0)
    go, grip, scripted = r.tree.children
    assert go.params["to"] == Pose(250.0, 0.0, 120.0)
    assert grip.params["speed"] == 0.5 and grip.params["wait_s"] == 0.5
    assert grip.params["thresholds"].ifg1 == 3.0 and grip.params["thresholds"].ifg4 == 0.15
    assert grip.params["force_n"] == 5.0 and grip.origins["force_n"].location is None
    assert scripted.params["script"] == "$literal"
    assert [n.path for n in r.nodes()] == ["tree/sequence", "tree/sequence[0]/go", "tree/sequence[1]/grip",
                                           "tree/sequence[2]/scripted"]
    assert len(r.files) == 2 and len(r.sha256) == 64
    settings = {s.key: s for s in r.settings}
    assert str(settings["limits.max_current_ma"].origin).endswith("food.yaml:1:26")
    assert settings["limits.max_current_ma"].unit == "mA"
    assert str(grip.origins["wait_s"].location).endswith("ok.yaml:12:39")


def test_sha256_changes_with_any_pulled_in_file(reg, write):
    sub = write("trees/subtrees/s.yaml", "subtree: s\ntree: {scripted: {script: S}}\n")
    p = write("trees/r.yaml", "recipe: r\ntree: {include: subtrees/s.yaml}\n")
    first = load_recipe(p, registry=reg).sha256
    sub.write_text("subtree: s\ntree: {scripted: {script: F}}\n")
    assert load_recipe(p, registry=reg).sha256 != first


def test_include_resolves_relative_to_the_file_then_the_root(reg, write):
    write("trees/subtrees/inner.yaml", "subtree: inner\ntree: {scripted: {}}\n")
    write("trees/subtrees/outer.yaml", "subtree: outer\ntree: {include: inner.yaml}\n")
    p = write("trees/examples/01.yaml", "recipe: ex\ntree: {include: subtrees/outer.yaml}\n")
    r = load_recipe(p, registry=reg)
    assert r.tree.path == "tree/outer/inner/scripted"
    assert r.root.name == "trees"


def test_include_through_a_symlink_out_of_the_root_is_refused(reg, write, tmp_path):
    outside = write("elsewhere/s.yaml", "subtree: s\ntree: {scripted: {}}\n")
    (tmp_path / "trees").mkdir(exist_ok=True)
    (tmp_path / "trees" / "link.yaml").symlink_to(outside)
    p = write("trees/r.yaml", "recipe: r\ntree: {include: link.yaml}\n")
    assert problems(p, reg)[0].startswith("2:17 tree/include: include path 'link.yaml' is outside the recipe roots")


def test_explicit_root_allows_a_wider_tree(reg, write, tmp_path):
    write("lib/s.yaml", "subtree: s\ntree: {scripted: {}}\n")
    p = write("trees/r.yaml", "recipe: r\ntree: {include: ../lib/s.yaml}\n")
    assert "outside the recipe roots" in problems(p, reg)[0]
    assert load_recipe(p, registry=reg, roots=[tmp_path]).tree.tag == "scripted"


def test_a_50_mb_file_is_refused_without_reading_it(reg, tmp_path):
    big = tmp_path / "big.yaml"
    with big.open("wb") as f:
        f.write(b"recipe: big\n" + b"#" * (50 * 1024 * 1024))
    assert problems(big, reg) == ["0:0 file is 52.4 MB, over the 1.0 MB limit for YAML files"]


def test_a_subtree_file_validates_standalone_with_required_params_unset(reg, monkeypatch):
    monkeypatch.chdir(HERE)
    v = validate_file("bad/subtrees/approach.yaml", registry=reg)
    assert v.kind == "subtree" and v.nodes == 3


def test_a_base_file_without_tree_validates_as_base(reg, write):
    v = validate_file(write("trees/base/b.yaml", "limits: {max_closure: 0.5}\n"), registry=reg)
    assert v.kind == "base" and v.recipe is None


def test_a_recipe_without_tree_is_an_error(reg, write):
    p = write("trees/r.yaml", "recipe: r\n")
    assert problems(p, reg) == ["1:1 the recipe has no 'tree:' (and extends none that has one)"]


def test_tree_is_inherited_through_extends(reg, write):
    write("trees/a.yaml", "recipe: a\nparams: {s: 0.5}\ntree: {grip: {speed: $s}}\n")
    p = write("trees/b.yaml", "recipe: b\nextends: a.yaml\nparams: {s: 0.7}\n")
    r = load_recipe(p, registry=reg)
    assert r.name == "b" and r.tree.params["speed"] == 0.7


def test_params_cannot_hold_references(reg, write):
    p = write("trees/r.yaml", "recipe: r\nparams: {a: 1, b: $a}\ntree: {scripted: {}}\n")
    assert problems(p, reg) == ["2:19 params.b: '$a': a params value cannot refer to another parameter "
                                "(write '$$' for a literal '$')"]


def test_dotted_reference_reaches_into_a_mapping(reg, write):
    p = write("trees/r.yaml", "recipe: r\nparams: {grip: {speed: 0.4}}\ntree: {grip: {speed: $grip.speed}}\n")
    assert load_recipe(p, registry=reg).tree.params["speed"] == 0.4
    p.write_text("recipe: r\nparams: {grip: {speed: 0.4}}\ntree: {grip: {speed: $grip.sped}}\n")
    assert problems(p, reg) == ["3:22 tree/grip: '$grip.sped': '$grip' has no field 'sped' "
                                "(did you mean 'speed'?) (it has speed)"]


def test_node_name_replaces_the_path_segment(reg, write):
    p = write("trees/r.yaml", "recipe: r\ntree:\n  sequence: {name: pick, memory: true, children: "
                              "[{grip: {name: squeeze_soft}}]}\n")
    r = load_recipe(p, registry=reg)
    assert [n.path for n in r.nodes()] == ["tree/pick", "tree/pick[0]/squeeze_soft"]


def test_unknown_tag_mentions_a_plugin_that_failed(reg, write):
    reg.problems.append("behaviour plugin mystage (pkg:Mystage) failed to load: boom")
    p = write("trees/r.yaml", "recipe: r\ntree: {mystage: {}}\n")
    assert problems(p, reg) == ["2:8 tree/mystage: unknown behaviour 'mystage'; behaviour plugin mystage "
                                "(pkg:Mystage) failed to load: boom"]


def test_too_many_nodes_are_refused(reg, write):
    kids = ", ".join(["{scripted: {}}"] * 5001)
    p = write("trees/r.yaml", f"recipe: r\ntree: {{sequence: {{memory: true, children: [{kids}]}}}}\n")
    assert problems(p, reg)[0].endswith("more than 5000 tree nodes: refused")


@pytest.mark.parametrize("text", ["", "# nothing here\n"])
def test_an_empty_recipe_is_refused_by_run_and_validate(reg, write, text):
    p = write("trees/empty.yaml", text)
    for load in (load_recipe, validate_file):
        with pytest.raises(RecipeError) as e:
            load(p, registry=reg)
        assert [pr.message.split(":")[0] for pr in e.value.problems] == [
            "the file is empty" + (" apart from comments" if text else "")]


def test_an_empty_subtree_is_refused_at_its_file(reg, write):
    write("trees/subtrees/blank.yaml", "# to do\n")
    p = write("trees/r.yaml", "recipe: r\ntree:\n  include: subtrees/blank.yaml\n")
    with pytest.raises(RecipeError) as e:
        load_recipe(p, registry=reg)
    assert [(pr.location.file.endswith("subtrees/blank.yaml"), pr.location.line, pr.message.split(":")[0])
            for pr in e.value.problems] == [(True, 1, "the file is empty apart from comments")]


def test_a_file_of_many_mistakes_lists_fifty_and_counts_the_rest(reg, write):
    keys = "".join(f"k{i}: 1\n" for i in range(1000))
    p = write("trees/many.yaml", "recipe: many\ntree: {scripted: {}}\n" + keys)
    with pytest.raises(RecipeError) as e:
        load_recipe(p, registry=reg)
    lines = str(e.value).splitlines()
    assert len(lines) == 51
    assert lines[0].endswith("many.yaml:3:1 unknown top-level key 'k0'")
    assert lines[-1].endswith("many.yaml:53:1 ... and 950 more problems from here on, not shown (fix the 50 above "
                              "first)")


def test_includes_nested_past_the_tree_depth_are_refused_not_a_recursion_error(reg, write):
    for i in range(80):
        write(f"trees/subtrees/s{i}.yaml", f"subtree: s{i}\ntree:\n  include: s{i + 1}.yaml\n")
    write("trees/subtrees/s80.yaml", "subtree: s80\ntree: {scripted: {}}\n")
    p = write("trees/deep.yaml", "recipe: deep\ntree:\n  include: subtrees/s0.yaml\n")
    with pytest.raises(RecipeError) as e:
        load_recipe(p, registry=reg)
    assert [(Path(pr.location.file).name, pr.location.line, pr.message) for pr in e.value.problems] == [
        ("s64.yaml", 3, "the tree is nested deeper than 64 levels (includes counted): refused")]


def test_a_with_value_nested_too_deep_once_substituted_is_refused(reg, write):
    write("trees/subtrees/sub.yaml", "subtree: sub\nparams: {script: S}\ntree: {scripted: {script: $script}}\n")
    p = write("trees/r.yaml", "recipe: r\nparams:\n  p: " + "[" * 60 + "]" * 60 + "\ntree:\n"
              "  include: subtrees/sub.yaml\n  with: {script: " + "[" * 50 + "$p" + "]" * 50 + "}\n")
    with pytest.raises(RecipeError) as e:
        load_recipe(p, registry=reg)
    assert [(pr.location.line, pr.message) for pr in e.value.problems] == [
        (6, "with.script: nested deeper than 100 levels once its references are substituted: refused")]


def test_a_recipe_that_is_not_utf8_is_refused_at_the_byte(reg, tmp_path):
    p = tmp_path / "trees" / "latin.yaml"
    p.parent.mkdir()
    p.write_bytes(b"recipe: caf\xe9\ntree: {scripted: {}}\n")
    with pytest.raises(RecipeError) as e:
        load_recipe(p, registry=reg)
    assert [(pr.location.line, pr.location.column, pr.message) for pr in e.value.problems] == [
        (1, 12, "not UTF-8 text: byte 0xe9 at byte offset 11 (save the file as UTF-8)")]


def test_a_recipe_path_the_file_system_refuses_is_one_line(reg, tmp_path):
    loop = tmp_path / "trees" / "loop.yaml"
    loop.parent.mkdir()
    loop.symlink_to(loop)
    for path, message in ((loop, "cannot read: Too many levels of symbolic links"),
                          (tmp_path / ("x" * 300 + ".yaml"), "cannot read: File name too long"),
                          (tmp_path / "a\0b.yaml", "cannot read: the path contains a NUL byte")):
        for load in (load_recipe, validate_file):
            with pytest.raises(RecipeError) as e:
                load(path, registry=reg)
            assert [pr.message for pr in e.value.problems] == [message]


def test_a_recipe_of_its_own_folder_extends_and_includes_the_shipped_trees(tmp_path):
    """A user's folder: its recipe extends base/food.yaml and includes a shipped subtree, both found
    in the built-in trees after the recipe's own folder."""
    mine = tmp_path / "line"
    mine.mkdir()
    (mine / "glazed.yaml").write_text(
        "recipe: glazed\nextends: base/food.yaml\nparams: {grasp_pose: {z_mm: 20}}\n"
        "tree:\n  sequence:\n    memory: true\n    children:\n"
        "      - include: subtrees/prepare.yaml\n        with: {grasp_pose: $grasp_pose}\n"
        "      - release: {}\n")
    r = load_recipe(mine / "glazed.yaml")
    assert r.files[1:] == (trees_root() / "base/food.yaml", trees_root() / "subtrees/prepare.yaml")
    assert r.root == mine.resolve()
    assert r.params["grasp_pose"]["z_mm"] == 20


def test_a_search_root_shadows_the_built_in_file_of_the_same_name(tmp_path, monkeypatch):
    mine, lib = tmp_path / "line", tmp_path / "lib"
    (lib / "subtrees").mkdir(parents=True)
    mine.mkdir()
    (lib / "subtrees" / "prepare.yaml").write_text("subtree: my_prepare\nparams: {grasp_pose: null}\n"
                                                    "tree: {wait: {duration_s: 0.1}}\n")
    (mine / "r.yaml").write_text("recipe: r\nextends: base/food.yaml\ntree:\n  include: subtrees/prepare.yaml\n"
                                 "  with: {grasp_pose: $grasp_pose}\n")
    assert load_recipe(mine / "r.yaml", roots=[lib]).tree.path == "tree/my_prepare/wait"
    monkeypatch.setenv("VFGRASP_TREES", str(lib))
    assert load_recipe(mine / "r.yaml").tree.path == "tree/my_prepare/wait"
    monkeypatch.delenv("VFGRASP_TREES")
    assert load_recipe(mine / "r.yaml").tree.path == "tree/prepare/sequence"
