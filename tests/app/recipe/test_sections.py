"""sections: `limits:` and `perception:` are validated against the declarations on the fields of
Limits and PerceptionSettings; what a recipe leaves out is the field's default."""

from __future__ import annotations

from vfgrasp_bt.app.recipe.loader import load_recipe
from vfgrasp_bt.core.limits import Limits
from vfgrasp_bt.core.params import params_of
from vfgrasp_bt.core.perception.settings import PerceptionSettings


def test_sections_take_values_units_and_defaults_from_the_declarations(reg, write):
    p = write("trees/r.yaml", "recipe: r\nlimits: {max_current_ma: '0.4 A', workspace_max_mm: [1, 2, '3 cm']}\n"
                              "perception: {diff_threshold_depth_mm: '1 cm'}\ntree: {scripted: {}}\n")
    r = load_recipe(p, registry=reg)
    assert r.limits == Limits(max_current_ma=400.0, workspace_max_mm=(1.0, 2.0, 30.0))
    assert r.perception == PerceptionSettings(diff_threshold_depth_mm=10.0)
    settings = {s.key: s for s in r.settings}
    for section, cls in (("limits", Limits), ("perception", PerceptionSettings)):
        for name, decl in params_of(cls).items():
            s = settings[f"{section}.{name}"]
            assert s.unit == decl.unit, name
            explicit = name in ("max_current_ma", "workspace_max_mm", "diff_threshold_depth_mm")
            assert (s.origin.location is None) is not explicit, name
            assert explicit or s.value == decl.default, name


def test_a_recipe_without_sections_gets_the_defaults(reg, write):
    r = load_recipe(write("trees/r.yaml", "recipe: r\ntree: {scripted: {}}\n"), registry=reg)
    assert r.limits == Limits() and r.perception == PerceptionSettings()
