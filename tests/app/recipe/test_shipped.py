"""The shipped recipes: the products extend the one visual-grasp tree and set only parameters; a
value keeps the file:line that set it through that chain; a renamed parameter is refused."""

from __future__ import annotations

import shutil

import pytest

from vfgrasp_bt.app.recipe.loader import load_recipe
from vfgrasp_bt.app.recipe.paths import trees_root
from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import RecipeError

PRODUCTS = ("toy_cake", "toy_cupcake", "sausage", "potato_chip", "cream_puff", "hamburger_steak")


@pytest.mark.parametrize("name", PRODUCTS)
def test_a_product_extends_the_visual_grasp_tree_and_sets_only_parameters(name):
    data = yamlsafe.load_file(trees_root() / f"{name}.yaml")
    assert data["extends"] == "base/visual_grasp.yaml"
    assert set(data) <= {"recipe", "version", "description", "extends", "object", "limits", "params"}
    assert load_recipe(trees_root() / f"{name}.yaml").files[1:3] == (
        trees_root() / "base/visual_grasp.yaml", trees_root() / "base/food.yaml")


def test_the_cream_puffs_ifg3_is_traced_from_its_recipe_to_the_squeeze():
    r = load_recipe(trees_root() / "cream_puff.yaml")
    squeeze = next(n for n in r.nodes() if n.tag == "squeeze")
    assert squeeze.params["thresholds"].ifg3 == 0.45
    origin = squeeze.origins["thresholds"]
    assert origin.location.file == "trees/cream_puff.yaml"
    hops = origin.note.removeprefix("via ").split(" -> ")
    assert [h.split(" at ")[0] for h in hops] == ["$squeeze_thresholds", "$squeeze_thresholds"]
    assert [h.split(" at ")[1].split(":")[0] for h in hops] == ["trees/base/visual_grasp.yaml",
                                                                "trees/subtrees/grasp.yaml"]
    ifg3 = next(s for s in r.settings if s.key == "params.squeeze_thresholds.ifg3")
    assert ifg3.origin.location.file == "trees/cream_puff.yaml"
    assert [(o.value, o.location.file) for o in ifg3.overridden] == [(0.6, "trees/base/food.yaml")]


def test_a_null_base_parameter_leaves_the_stage_default_and_a_product_value_reaches_it():
    lift = next(n for n in load_recipe(trees_root() / "cream_puff.yaml").nodes() if n.tag == "lift")
    assert lift.params["lift_mm"] == 50.0 and lift.origins["lift_mm"].location is None
    assert lift.origins["lift_mm"].note.startswith("(null at trees/base/food.yaml:")
    steak = next(n for n in load_recipe(trees_root() / "hamburger_steak.yaml").nodes() if n.tag == "lift")
    assert (steak.params["tighten_step"], steak.params["max_tightens"]) == (0.05, 5)


def test_a_renamed_parameter_is_refused_with_its_new_name(tmp_path):
    root = tmp_path / "trees"
    shutil.copytree(trees_root(), root)
    (root / "puff_v2.yaml").write_text("recipe: puff_v2\nversion: 1\nextends: cream_puff.yaml\n"
                                       "params:\n  squeeze: {ifg3: 0.5}\n  squeeze_settle: 3\n")
    with pytest.raises(RecipeError) as e:
        load_recipe(root / "puff_v2.yaml")
    assert [str(p).split(" ", 1)[1] for p in e.value.problems] == [
        "params.squeeze: not used by the tree (did you mean 'squeeze_thresholds'?)",
        "params.squeeze_settle: not used by the tree (did you mean 'squeeze_settle_frames'?)"]
    assert [(p.location.line, p.location.column) for p in e.value.problems] == [(5, 3), (6, 3)]
