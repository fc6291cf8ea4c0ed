"""load_recipe_with_overrides: dotted paths layered over a recipe's params, checked like the recipe's own
values and reported where the override was asked for, with 'sweep override' as the provenance."""

from __future__ import annotations

import pytest

from vfgrasp_bt.app.recipe.explain import entries
from vfgrasp_bt.app.recipe.loader import SWEEP_OVERRIDE, load_recipe, load_recipe_with_overrides
from vfgrasp_bt.app.recipe.paths import trees_root
from vfgrasp_bt.core.errors import Location, RecipeError

PUFF = trees_root() / "cream_puff.yaml"
AT = Location("study.yaml", 4, 3)


def squeeze(recipe):
    return next(n for n in recipe.nodes() if n.tag == "squeeze")


def problems(overrides: dict) -> list[str]:
    with pytest.raises(RecipeError) as e:
        load_recipe_with_overrides(PUFF, overrides, dict.fromkeys(overrides, AT))
    return [str(p) for p in e.value.problems]


def test_an_override_reaches_the_stage_converted_and_the_rest_stays():
    plain = squeeze(load_recipe(PUFF))
    got = squeeze(load_recipe_with_overrides(PUFF, {"squeeze_thresholds.ifg3": "300 um", "squeeze_speed": 0.03}))
    assert got.params["thresholds"].ifg3 == pytest.approx(0.3)
    assert got.params["speed"] == 0.03
    # the fields not overridden keep the recipe's (cream_puff.yaml) and the base's (food.yaml) values
    assert got.params["thresholds"].ifg1 == plain.params["thresholds"].ifg1 == 0.01
    assert got.params["thresholds"].ifg2 == plain.params["thresholds"].ifg2 == 8.0


def test_provenance_says_sweep_override_and_what_it_replaced():
    recipe = load_recipe_with_overrides(PUFF, {"squeeze_thresholds.ifg3": 0.5}, {"squeeze_thresholds.ifg3": AT})
    row = next(e for e in entries(recipe) if e.key == "params.squeeze_thresholds.ifg3")
    assert (row.value, row.origin.location, row.origin.note) == (0.5, AT, SWEEP_OVERRIDE)
    assert [(o.value, o.location.file) for o in row.overridden] == [(0.6, "trees/base/food.yaml"),
                                                                   (0.45, "trees/cream_puff.yaml")]
    untouched = next(e for e in entries(recipe) if e.key == "params.squeeze_thresholds.ifg1")
    assert untouched.origin.note != SWEEP_OVERRIDE
    assert squeeze(recipe).origins["thresholds"].location == AT


def test_the_plain_recipe_is_not_changed_by_an_earlier_override():
    load_recipe_with_overrides(PUFF, {"squeeze_speed": 0.03})
    assert squeeze(load_recipe(PUFF)).params["speed"] == 0.04


def test_paths_the_params_do_not_have_are_refused_with_the_near_miss():
    assert problems({"squeze_speed": 0.03}) == [
        "study.yaml:4:3 params.squeze_speed: the recipe has no parameter 'squeze_speed' "
        "(did you mean 'squeeze_speed'?)"]
    assert problems({"squeeze_thresholds.ifg5": 1}) == [
        "study.yaml:4:3 params.squeeze_thresholds.ifg5: params.squeeze_thresholds has no field 'ifg5' "
        "(did you mean 'ifg4'?)"]
    assert problems({"lift_mm.x": 1}) == [
        "study.yaml:4:3 params.lift_mm.x: params.lift_mm is null (the stages' defaults): override it whole"]


def test_a_path_given_twice_is_refused():
    got = problems({"squeeze_thresholds": {"ifg1": 0.02}, "squeeze_thresholds.ifg1": 0.03})
    assert got == [
        "study.yaml:4:3 params.squeeze_thresholds: overridden twice (also through 'squeeze_thresholds.ifg1')",
        "study.yaml:4:3 params.squeeze_thresholds.ifg1: overridden twice (also through 'squeeze_thresholds')"]


def test_a_wrong_value_is_reported_at_the_override_by_the_stage_it_reaches():
    (got,) = problems({"squeeze_speed": "3 mm"})
    assert got.startswith("study.yaml:4:3 tree/sequence[1]/retry/sequence[0]/grasp/sequence[2]/squeeze: speed: "
                          "'3 mm' is a length, expected a rate in 1/s")
    (got,) = problems({"squeeze_thresholds.ifg3": -1})
    assert "thresholds.ifg3: -1 mm is below the minimum 0 mm" in got and got.startswith("study.yaml:4:3 ")


def test_a_mapping_override_merges_into_the_value_like_an_extends_layer():
    recipe = load_recipe_with_overrides(PUFF, {"squeeze_thresholds": {"ifg2": 5.0}})
    t = squeeze(recipe).params["thresholds"]
    assert (t.ifg1, t.ifg2, t.ifg3) == (0.01, 5.0, 0.45)
