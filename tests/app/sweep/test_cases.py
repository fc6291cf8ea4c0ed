"""Cases: the grid's product times the random draws, integers for an integer parameter, and ids that
stay the same for the same case and change with anything that decides its result."""

from __future__ import annotations

import dataclasses

from vfgrasp_bt.app.sweep.cases import case_id, cases, columns, flat, points

from .study_fixture import make_study


def test_points_are_the_grid_times_the_draws_in_spec_order():
    study = make_study(samples=3)
    got = points(study)
    assert len(got) == 2 * 3
    assert [list(p) for p in got] == [["squeeze_thresholds.ifg3", "squeeze_speed", "contact_stall_frames"]] * 6
    assert [p["squeeze_thresholds.ifg3"] for p in got] == [0.3, 0.3, 0.3, 0.6, 0.6, 0.6]
    # the same draws for each grid value, within the ranges; integers for the integer parameter
    assert [p["squeeze_speed"] for p in got[:3]] == [p["squeeze_speed"] for p in got[3:]]
    assert all(0.02 <= p["squeeze_speed"] <= 0.06 for p in got)
    assert all(isinstance(p["contact_stall_frames"], int) and 0 <= p["contact_stall_frames"] <= 5 for p in got)
    assert len({p["squeeze_speed"] for p in got}) == 3


def test_draws_repeat_for_the_sample_seed_and_change_with_it():
    study = make_study()
    assert points(study) == points(make_study())
    assert points(dataclasses.replace(study, sample_seed=1)) != points(study)


def test_cases_nest_points_items_cells_seeds_with_distinct_ids():
    study = make_study(seeds=2, samples=3)
    got = cases(study)
    assert len(got) == 6 * 2 * 1 * 2
    assert [(c.item_label, c.seed) for c in got[:4]] == [("cream_puff", 0), ("cream_puff", 1), ("tofu", 0),
                                                        ("tofu", 1)]
    assert len({c.id for c in got}) == len(got)
    assert [c.id for c in cases(make_study(seeds=2, samples=3))] == [c.id for c in got]


def test_the_id_changes_with_what_decides_the_result_only():
    study = make_study()
    item, cell = study.items[0], study.cells[0]
    params = {"squeeze_thresholds.ifg3": 0.3, "squeeze_speed": 0.03, "contact_stall_frames": 2}
    base = case_id(study, params, item, cell, 0)
    assert case_id(study, dict(reversed(params.items())), item, cell, 0) == base
    assert case_id(dataclasses.replace(study, name="renamed", spec=study.spec.with_name("x.yaml")), params, item,
                   cell, 0) == base
    changed = [case_id(study, {**params, "squeeze_speed": 0.031}, item, cell, 0),
               case_id(study, params, study.items[1], cell, 0),
               case_id(study, params, item, ("sim", "other config"), 0),
               case_id(study, params, item, cell, 1),
               case_id(dataclasses.replace(study, recipe_sha256="e" * 64), params, item, cell, 0),
               case_id(dataclasses.replace(study, randomise=False), params, item, cell, 0),
               case_id(dataclasses.replace(study, timeout_s=30.0), params, item, cell, 0)]
    assert len({base, *changed}) == 1 + len(changed)


def test_a_row_flattens_to_the_table_columns():
    study = make_study()
    row = {"id": "x", "params": {"squeeze_speed": 0.03, "squeeze_thresholds.ifg3": 0.3,
                                 "contact_stall_frames": 1}, "item": "tofu", "seed": 0}
    assert list(flat(row))[:4] == ["id", "squeeze_speed", "squeeze_thresholds.ifg3", "contact_stall_frames"]
    assert columns(study)[:4] == ("id", "squeeze_thresholds.ifg3", "squeeze_speed", "contact_stall_frames")
    assert columns(study)[-1] == "wall_s"
