"""sections: the limits declarations cover exactly the fields of types.Limits, with their defaults."""

from __future__ import annotations

import dataclasses

from vfgrasp_bt.app.recipe.sections import LIMIT_PARAMS, perception_class, perception_params
from vfgrasp_bt.core.types import Limits


def test_limit_declarations_match_the_limits_dataclass():
    fields = {f.name: f.default for f in dataclasses.fields(Limits)}
    assert set(LIMIT_PARAMS) == set(fields)
    for name, default in fields.items():
        assert LIMIT_PARAMS[name].coerce(default) == default


def test_perception_params_come_from_the_settings_metadata():
    cls = perception_class()
    assert cls is not None
    params = perception_params(cls)
    assert params["diff_threshold_depth_mm"].unit == "mm"
    assert params["diff_threshold_depth_mm"].coerce("1 cm") == 10.0
