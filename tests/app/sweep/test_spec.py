"""The sweep spec: parameters checked against the recipe and converted to the declarations they reach,
items, cells and seeds in their forms, and every problem at once with file:line:column."""

from __future__ import annotations

from pathlib import Path

import pytest

from vfgrasp_bt.app.recipe.paths import trees_root
from vfgrasp_bt.app.sweep.spec import SweepSpecError, load_study


def spec(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "study.yaml"
    p.write_text(text)
    return p


def problems(path: Path) -> list[str]:
    with pytest.raises(SweepSpecError) as e:
        load_study(path)
    return [str(p).removeprefix(f"{path}:") for p in e.value.problems]  # line:column message


def where(tree: str, before: str = "squeeze_speed: ") -> str:
    """line:column of the `$squeeze_speed` a shipped tree passes on (after `before`)."""
    for n, line in enumerate((trees_root() / tree).read_text().splitlines(), 1):
        if (at := line.find(before + "$squeeze_speed")) >= 0:
            return f"{n}:{at + len(before) + 1}"
    raise AssertionError(f"{tree} passes no $squeeze_speed")


def test_a_study_with_units_reaches_the_declarations(tmp_path):
    study = load_study(spec(tmp_path, """\
sweep: puff
recipe: cream_puff
params:
  squeeze_thresholds.ifg3: {grid: [0.3 mm, 450 um, 0.6]}
  squeeze_speed: {random: [0.02, 0.06]}
  contact_stall_frames: {random: [0, 5]}
  contact_speed: 0.25
samples: 3
items: [cream_puff, {family: baked_fragile, count: 2, seed: 1}]
cells: [sim, sim_848]
seeds: {first: 10, count: 2}
"""))
    ifg3, speed, stall, contact = study.parameters
    assert (ifg3.kind, ifg3.values, ifg3.unit) == ("grid", pytest.approx((0.3, 0.45, 0.6)), "mm")
    assert (speed.kind, speed.low, speed.high, speed.unit) == ("random", 0.02, 0.06, "1/s")
    assert stall.declaration.type is int and stall.declaration.name == "stall_frames"
    assert (contact.kind, contact.values) == ("fixed", (0.25,))
    assert [i.label for i in study.items] == ["cream_puff", "baked_fragile_s1_0", "baked_fragile_s1_1"]
    assert [c for c, _ in study.cells] == ["sim", "sim_848"]
    assert study.seeds == (10, 11)
    assert study.name == "puff" and study.recipe.name == "cream_puff.yaml" and study.randomise is True


def test_items_default_to_the_recipes_object_and_seeds_count_from_zero(tmp_path):
    study = load_study(spec(tmp_path, "recipe: cream_puff\nparams: {squeeze_speed: {grid: [0.03, 0.05]}}\n"
                                      "seeds: 3\n"))
    assert [i.label for i in study.items] == ["cream_puff"]
    assert study.seeds == (0, 1, 2) and study.name == "study"


def test_an_object_file_beside_the_spec_is_an_item(tmp_path):
    from drivers.sim.catalogue import OBJECTS_DIR

    (tmp_path / "items").mkdir()
    text = (OBJECTS_DIR / "tofu.yaml").read_text().replace("name: tofu", "name: firm_tofu")
    (tmp_path / "items" / "firm_tofu.yaml").write_text(text)
    study = load_study(spec(tmp_path, "recipe: cream_puff\nparams: {squeeze_speed: 0.03}\n"
                                      "items: [items/firm_tofu.yaml, tofu]\n"))
    assert [i.label for i in study.items] == ["firm_tofu", "tofu"]
    assert study.items[0].key.split(":")[1] != study.items[1].key.split(":")[1]


def test_every_problem_is_reported_with_its_place(tmp_path):
    got = problems(spec(tmp_path, """\
sweep: bad
recipe: cream_puff
params:
  squeeze_thresholds.ifg5: {grid: [0.3 mm]}
  squeeze_speed: {random: [0.02 mm, 0.06]}
  max_travel: {random: [0.3, 0.1]}
  lift_mm: {grid: [3], random: [1, 4]}
  contact_speed: {grid: []}
samples: 0
items: [cream_pufff, nothere.yaml, {family: baked_fragil}]
cells: [sim, lab.example]
seeds: [1, 1]
timeout_s: 5 mm
itemz: 3
"""))
    assert got == [
        "4:3 params.squeeze_thresholds.ifg5: params.squeeze_thresholds has no field 'ifg5' (did you mean 'ifg4'?)",
        "5:28 tree/sequence[1]/retry/sequence[0]/grasp/sequence[2]/squeeze: speed: '0.02 mm' is a length, expected "
        f"a rate in 1/s (via $squeeze_speed at trees/base/visual_grasp.yaml:{where('base/visual_grasp.yaml')} "
        f"-> $squeeze_speed at trees/subtrees/grasp.yaml:{where('subtrees/grasp.yaml', 'speed: ')})",
        "6:24 params.max_travel: random [low, high] needs low < high, got [0.3, 0.1]",
        "7:12 params.lift_mm: one of grid or random, alone (got grid, random)",
        "8:25 params.contact_speed: grid takes a list of values, got []",
        "9:10 'samples' must be a whole number >= 1, got 0",
        "10:9 item 'cream_pufff': no such object in the catalogue (did you mean 'cream_puff'?); objects: cream_puff, "
        "egg, hamburger_steak, potato_chip, sausage, strawberry, tofu, toy_cake, toy_cupcake",
        f"10:22 object file 'nothere.yaml' not found (looked for {tmp_path / 'nothere.yaml'})",
        "10:45 no product family 'baked_fragil' (did you mean 'baked_fragile'?); families: baked_fragile, elongated, "
        "flat_thin, fried_greasy, meat_portions, rigid_cups, round_produce, soft_gels, wrapped_boxed",
        "11:14 cell 'lab.example' is a 'hardware' cell: a sweep runs on simulated cells (ground truth judges every "
        "case)",
        "12:8 'seeds' lists a seed twice: [1, 1]",
        "13:12 timeout_s: '5 mm' is a length, expected a time in s",
        "14:1 unknown key 'itemz' (did you mean 'items'?)",
    ]


def test_random_parameters_need_samples_and_samples_need_one(tmp_path):
    assert problems(spec(tmp_path, "recipe: cream_puff\nparams: {squeeze_speed: {random: [0.02, 0.06]}}\n")) == [
        "2:9 random parameters need 'samples' (how many draws)"]
    assert problems(spec(tmp_path, "recipe: cream_puff\nparams: {squeeze_speed: 0.03}\nsamples: 4\n")) == [
        "3:10 'samples' draws random parameters, and none is random"]


def test_a_missing_recipe_is_named_with_the_near_miss(tmp_path):
    got = problems(spec(tmp_path, "recipe: cream_puf\nparams: {squeeze_speed: 0.03}\n"))
    assert got == [f"1:9 recipe 'cream_puf' not found (looked for {tmp_path / 'cream_puf'} and "
                   "trees/cream_puf.yaml) (did you mean 'cream_puff'?)"]


def test_a_broken_spec_file_is_one_line(tmp_path):
    assert problems(spec(tmp_path, "recipe: [unclosed\n")) [0].startswith("2:1 YAML syntax error")
    assert problems(spec(tmp_path, "- a list\n")) == [
        f"{tmp_path / 'study.yaml'} a sweep spec must be a mapping of sweep, description, recipe, params, samples, "
        "sample_seed, items, cells, seeds, randomise, timeout_s"]


def test_the_documented_example_spec_loads_with_the_cases_it_announces():
    from vfgrasp_bt.app.sweep.cases import cases

    root = Path(__file__).resolve().parents[3]
    study = load_study(root / "docs/sweep_cream_puff.yaml")
    assert [p.path for p in study.parameters] == ["squeeze_thresholds.ifg3", "squeeze_speed"]
    assert len(study.items) == 3 and study.seeds == (0, 1, 2)
    assert len(cases(study)) == 108 == 3 * 4 * 3 * 3
