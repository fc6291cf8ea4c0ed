"""Product family files: the shipped ones validate and cover a food line's products; a wrong file
gets file:line:column errors."""

from __future__ import annotations

import pytest

from drivers.sim.family import (
    FAMILIES_DIR,
    envelope_volume_cm3,
    family_names,
    load_families,
    load_family,
    load_family_file,
    size_bounds,
)
from vfgrasp_bt.core.errors import ObjectFileError


def test_the_shipped_families_validate_and_say_where_their_ranges_come_from():
    families = {f.name: f for f in load_families()}
    assert len(families) >= 8 and set(families) == set(family_names())
    for f in families.values():
        assert f.sources and all(len(s) > 20 for s in f.sources), f.name
        assert f.description and f.variants


def _ranges(family, attr):
    spans = [getattr(v.props, attr) for v in load_family(family).variants]
    return [s for s in spans if s is not None]


def test_the_families_cover_what_a_food_line_handles():
    # very soft gels and doughs: 1-10 kPa
    assert all(1e3 <= s.low and s.high <= 1e4 and s.log for s in _ranges("soft_gels", "young_pa"))
    # fried or greasy pieces: friction 0.2-0.3
    assert all(0.2 <= s.low and s.high <= 0.3 for s in _ranges("fried_greasy", "friction"))
    # fragile baked goods: stiff (rigid) yet breaking at a few newtons
    assert not _ranges("baked_fragile", "young_pa")
    assert all(s.high <= 10.0 for s in _ranges("baked_fragile", "max_pad_force_n"))
    # elongated items along either axis
    axes = {a for v in load_family("elongated").variants for a, _ in v.axes}
    assert {"x", "y"} <= axes
    # flat thin items
    assert all(size_bounds(v.sizes)["z"][1] <= 16 for v in load_family("flat_thin").variants)
    # rigid containers: heavy (some over 300 g)
    cups = load_family("rigid_cups")
    assert not _ranges("rigid_cups", "young_pa")
    top = max(envelope_volume_cm3(s, "z", tuple(size_bounds(v.sizes)[a][1] for a in "xyz")) * v.props.density_g_cm3.high
              for v in cups.variants for s, _ in v.shapes)
    assert top > 300
    # small round produce and wrapped / boxed items exist too
    assert {"round_produce", "wrapped_boxed"} <= set(family_names())


def test_envelope_volumes():
    assert envelope_volume_cm3("box", "z", (10.0, 20.0, 30.0)) == pytest.approx(6.0)
    assert envelope_volume_cm3("cylinder", "y", (20.0, 100.0, 20.0)) == pytest.approx(3.14159 * 10.0, rel=1e-4)
    assert envelope_volume_cm3("ellipsoid", "z", (20.0, 20.0, 20.0)) == pytest.approx(4.18879, rel=1e-4)
    assert envelope_volume_cm3("capsule", "z", (20.0, 20.0, 20.0)) == pytest.approx(4.18879, rel=1e-4)


GOOD = """name: things
description: Test things.
variants:
  - label: block
    weight: 2
    shape: box
    size_mm: {x: [30, 50], y: {of: x, ratio: [1, 2]}, z: [10, 20]}
  - label: roll
    shape: {cylinder: 1, capsule: 1}
    axis: {y: 1}
    size_mm: {x: [20, 30], y: [60, 90], z: {of: x}}
    young_pa: rigid
    damage: {max_pad_force_n: 30}
density_g_cm3: [0.5, 1.0]
young_pa: [10000, 50000]
poisson: [0.3, 0.4]
friction: [0.3, 0.5]
damage: {max_pad_force_n: [5, 10], max_strain: [0.2, 0.3]}
appearance:
  colors:
    - hsv: {h: [10, 30], s: [100, 200], v: [100, 200]}
  texture: {dots: [0.1, 0.2], texels: 32, contrast: [0.2, 0.4]}
placement: {x_mm: [-4, 4], y_mm: [-4, 4], yaw_deg: [-20, 20]}
sources: ["made up for a test"]
"""


def _write(tmp_path, text, name="things"):
    p = tmp_path / f"{name}.yaml"
    p.write_text(text)
    return p


def _problems(tmp_path, text, name="things"):
    p = _write(tmp_path, text, name)
    with pytest.raises(ObjectFileError) as e:
        load_family_file(p)
    return p, str(e.value)


def test_a_good_family_loads_with_variant_overrides(tmp_path):
    f = load_family_file(_write(tmp_path, GOOD))
    block, roll = f.variants
    assert (block.label, block.weight, block.shapes) == ("block", 2.0, (("box", 1.0),))
    assert [a for a, _ in block.sizes] == ["x", "z", "y"], "aspect rules are drawn after what they refer to"
    assert block.props.young_pa.log and block.props.max_strain is not None
    assert roll.props.young_pa is None and roll.props.poisson is None and roll.props.max_strain is None
    assert roll.props.max_pad_force_n.low == 30.0 and roll.axes == (("y", 1.0),)


def test_mistakes_are_named_with_file_line_and_column(tmp_path):
    text = (GOOD.replace("weight: 2", "wieght: 2")
            .replace("friction: [0.3, 0.5]", "friction: [0.5, 0.3]")
            .replace("shape: box", "shape: boxx"))
    p, msg = _problems(tmp_path, text)
    assert f"{p}:5:5 unknown key 'variants[0].wieght' (did you mean 'weight'?)" in msg
    assert f"{p}:17:11 'friction' low 0.5 is above high 0.3" in msg
    assert f"{p}:6:12 'variants[0].shape' must be one of box" in msg and "got 'boxx' (did you mean 'box'?)" in msg


def test_sizes_that_cannot_fit_between_the_fingers_are_refused(tmp_path):
    p, msg = _problems(tmp_path, GOOD.replace("{x: [30, 50], y: {of: x", "{x: [30, 95], y: {of: x"))
    assert f"{p}:7:14 'variants[0].size_mm.x' can reach 95 mm: at most 90 mm fit between the open fingers" in msg
    p, msg = _problems(tmp_path, GOOD.replace("y: {of: x, ratio: [1, 2]}", "y: {of: z}").replace(
        "z: [10, 20]}", "z: {of: y}}"))
    assert "'variants[0].size_mm' aspect rules go round in a circle (y, z)" in msg


def test_hand_coloured_ranges_are_refused(tmp_path):
    p, msg = _problems(tmp_path, GOOD.replace("h: [10, 30]", "h: [100, 120]"))
    assert f"{p}:21:12 'appearance.colors[0].hsv' overlaps the hand's HSV range" in msg
    p, msg = _problems(tmp_path, GOOD.replace("- hsv: {h: [10, 30], s: [100, 200], v: [100, 200]}",
                                              "- palette: [[200, 70, 20]]"))
    assert f"{p}:21:16 colour [200, 70, 20]" in msg and "fall in the hand's HSV range" in msg


def test_soft_only_shapes_and_keys_and_a_rigid_shell_needs_a_mass(tmp_path):
    p, msg = _problems(tmp_path, GOOD.replace("shape: box", "shape: capsule"))
    assert f"{p}:6:12 a soft variant (young_pa) cannot have shape 'capsule'" in msg
    p, msg = _problems(tmp_path, GOOD.replace("    young_pa: rigid\n", "    young_pa: rigid\n    poisson: 0.3\n"))
    assert f"{p}:13:14 'poisson' needs young_pa (a rigid item has none)" in msg
    p, msg = _problems(tmp_path, GOOD.replace("shape: {cylinder: 1, capsule: 1}", "shape: thin_shell").replace(
        "    axis: {y: 1}\n", ""))
    assert f"{p}:9:12 a thin_shell needs mass_g" in msg


def test_name_sources_and_density_or_mass(tmp_path):
    p, msg = _problems(tmp_path, GOOD, name="other")
    assert f"{p}:1:7 name 'things' must equal the file name 'other'" in msg, "the stem is the item names' prefix"
    p, msg = _problems(tmp_path, GOOD.replace('sources: ["made up for a test"]', "sources: []"))
    assert "'sources' must be a non-empty list" in msg
    p, msg = _problems(tmp_path, GOOD.replace("density_g_cm3: [0.5, 1.0]", "density_g_cm3: [0.5, 9]"))
    assert "'density_g_cm3' must stay above 0 g/cm^3 and at most 5 g/cm^3, got [0.5, 9]" in msg
    p, msg = _problems(tmp_path, GOOD.replace("density_g_cm3: [0.5, 1.0]", "mass_g: 20\ndensity_g_cm3: 1"))
    assert "give exactly one of 'mass_g' and 'density_g_cm3'" in msg


def test_an_unknown_family_suggests_the_near_miss():
    with pytest.raises(ObjectFileError, match=r"soft_gel no such product family \(did you mean 'soft_gels'\?\)"):
        load_family("soft_gel")
    assert load_family(str(FAMILIES_DIR / "soft_gels.yaml")).name == "soft_gels"
