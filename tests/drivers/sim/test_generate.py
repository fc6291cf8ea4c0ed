"""Objects drawn from product families: deterministic in the seed, always valid for the cell."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from drivers.sim.catalogue import SOFT_SHAPES, in_hand_range, load_directory, parse_object
from drivers.sim.family import family_names, load_families, load_family
from drivers.sim.generate import draw_object, generate, object_text, write_items
from vfgrasp_bt.core import yamlsafe

FAMILIES = {f.name: f for f in load_families()}


def assert_fits_the_cell(spec) -> None:
    """What drivers/sim/catalogue.py demands of every item, checked on the parsed spec."""
    assert spec.size_mm[0] <= 90.0 and all(1.0 <= v <= 300.0 for v in spec.size_mm)
    p = spec.placement
    assert all(abs(v) <= 20.0 for v in (*p.x_mm, *p.y_mm))
    assert not spec.soft or spec.shape in SOFT_SHAPES
    assert 0 < spec.mass_g <= 2000.0 and 0 < spec.friction <= 3.0
    assert not any(in_hand_range(c) for c in spec.appearance.colors_bgr)
    assert spec.sources


def test_the_same_seed_writes_the_same_bytes_and_another_seed_other_items(tmp_path):
    family = FAMILIES["soft_gels"]
    a = write_items(generate(family, 4, 7), tmp_path / "a")
    b = write_items(generate(family, 4, 7), tmp_path / "b")
    assert [p.name for p in a] == [f"soft_gels_s7_{k}.yaml" for k in range(4)]
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    other = generate(family, 4, 8)
    assert all(x.text != y.text for x, y in zip(generate(family, 4, 7), other, strict=True))


def test_a_larger_count_extends_a_smaller_one():
    family = FAMILIES["elongated"]
    assert [i.text for i in generate(family, 2, 3)] == [i.text for i in generate(family, 5, 3)[:2]]


def test_written_files_load_back_as_the_same_objects(tmp_path):
    items = generate(FAMILIES["wrapped_boxed"], 3, 0)
    write_items(items, tmp_path)
    loaded = {s.name: s for s in load_directory(tmp_path)}
    for item in items:
        assert loaded[item.name].size_mm == item.spec.size_mm and loaded[item.name].mass_g == item.spec.mass_g


def test_every_family_draws_valid_items_of_each_variant():
    for family in FAMILIES.values():
        labels = set()
        for item in generate(family, 40, 0):
            assert_fits_the_cell(item.spec)
            labels.add(item.spec.description.rsplit(" (", 1)[0])
        assert labels == {v.label for v in family.variants}, f"{family.name}: 40 items show every variant"


@settings(max_examples=40, deadline=None, derandomize=True, database=None)  # the same examples every run
@given(family=st.sampled_from(sorted(FAMILIES)), seed=st.integers(0, 2**32 - 1), k=st.integers(0, 500))
def test_any_seed_draws_a_valid_object_and_the_same_one_again(family, seed, k):
    fam = FAMILIES[family]
    obj = draw_object(fam, seed, k)
    assert obj == draw_object(fam, seed, k)
    assert obj["name"] == f"{family}_s{seed}_{k}"
    file = f"{obj['name']}.yaml"
    spec = parse_object(yamlsafe.load_text(object_text(fam, seed, k, obj), file), file)
    assert_fits_the_cell(spec)


def test_family_names_are_the_file_stems():
    assert family_names() == sorted(FAMILIES)
    assert load_family("rigid_cups") == FAMILIES["rigid_cups"]
