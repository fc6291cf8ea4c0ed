"""Recipe parameters no node uses: refused with the near miss among the used names; inherited ones
and a resolved recipe's record are not checked."""

from __future__ import annotations

from pathlib import Path

import pytest

from vfgrasp_bt.app.recipe.loader import load_recipe
from vfgrasp_bt.app.recipe.unused import near_miss, referenced
from vfgrasp_bt.core.errors import RecipeError
from vfgrasp_bt.core.yamlsafe import load_text


def test_referenced_names_the_parameters_of_every_reference():
    tree = load_text("sequence:\n  children: [{go: {to: $pose.x_mm}}, {include: s.yaml, with: {a: $b, c: $$d}}]\n",
                     "t.yaml")
    assert referenced(tree) == {"pose", "b"}


def test_near_miss_prefers_an_alike_value_holding_the_words():
    used = {"squeeze_speed": 0.05, "squeeze_thresholds": {"ifg1": 0.02, "ifg3": 0.6}, "squeeze_settle_frames": None}
    assert near_miss("squeeze", {"ifg3": 0.45}, used) == " (did you mean 'squeeze_thresholds'?)"
    assert near_miss("squeeze", 0.04, used) == " (did you mean 'squeeze_speed'?)"
    assert near_miss("settle_frames", 6, {**used, "contact_stall_frames": 3}) == \
        " (did you mean 'squeeze_settle_frames'?)"
    assert near_miss("squeeze_sped", 0.04, used) == " (did you mean 'squeeze_speed'?)"


def test_near_miss_is_empty_for_unlike_values_and_far_names():
    used = {"grip_speed": 0.3, "pose": {"x_mm": 1}}
    assert near_miss("grip_mode", "firm", used) == ""
    assert near_miss("pose", 3, {"pose_b": {"x_mm": 1}}) == ""
    assert near_miss("dwell", 0.3, used) == ""


def problems(path: Path, reg) -> list[str]:
    with pytest.raises(RecipeError) as e:
        load_recipe(path, registry=reg)
    return [str(p) for p in e.value.problems]


def test_inherited_unused_parameters_are_not_errors(reg, write, tmp_path):
    write("trees/base/b.yaml", "params: {spot: {x_mm: 1, y_mm: 0, z_mm: 2}, speed: 0.5, other_tree_knob: 3}\n")
    p = write("trees/r.yaml", "recipe: r\nextends: base/b.yaml\nparams: {speed: 0.7}\ntree:\n  sequence:\n"
                              "    memory: true\n    children: [go: {to: $spot}, grip: {speed: $speed}]\n")
    assert load_recipe(p, registry=reg).tree.children[1].params["speed"] == 0.7
    q = write("trees/q.yaml", "recipe: q\nextends: r.yaml\nparams: {sped: 0.6, other_tree_knob: 4}\n")
    assert problems(q, reg) == [
        f"{tmp_path / 'trees/q.yaml'}:3:10 params.sped: not used by the tree (did you mean 'speed'?)",
        f"{tmp_path / 'trees/q.yaml'}:3:21 params.other_tree_knob: not used by the tree"]


def test_an_entry_a_misspelt_reference_meant_is_not_reported_twice(reg, write):
    p = write("trees/r.yaml", "recipe: r\nparams: {speed: 0.5}\ntree: {grip: {speed: $sped}}\n")
    assert [m.split(" ", 1)[1] for m in problems(p, reg)] == [
        "tree/grip: unknown parameter reference '$sped' (did you mean 'speed'?) (recipe params: speed)"]


def test_a_tree_without_references_keeps_its_params_as_a_record(reg, write):
    p = write("trees/r.yaml", "recipe: r\nparams: {speed: 0.5}\ntree: {grip: {speed: 0.5}}\n")
    assert load_recipe(p, registry=reg).params == {"speed": 0.5}
