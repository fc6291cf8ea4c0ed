"""The object catalogue loads, and bad object files get file:line:column errors."""

from __future__ import annotations

import pytest

from drivers.sim.catalogue import in_hand_range, load_catalogue, load_object, load_object_file
from vfgrasp_bt.core.errors import ObjectFileError

PAPER_AND_MORE = {"toy_cake", "toy_cupcake", "sausage", "potato_chip", "cream_puff",
                  "hamburger_steak", "tofu", "strawberry", "egg"}


def test_catalogue_has_the_objects_with_sources_and_no_hand_colour():
    specs = {s.name: s for s in load_catalogue()}
    assert PAPER_AND_MORE <= set(specs)
    for s in specs.values():
        assert s.sources, f"{s.name}: cite where the numbers come from"
        assert not any(in_hand_range(c) for c in s.appearance.colors_bgr)
        assert s.appearance.texture is not None, f"{s.name}: needs a texture for optical flow"
    assert specs["tofu"].soft and not specs["egg"].soft
    assert len(specs["toy_cake"].appearance.colors_bgr) == 3


def _write(tmp_path, name, text):
    p = tmp_path / f"{name}.yaml"
    p.write_text(text)
    return p


GOOD = """name: thing
shape: box
size_mm: [40, 40, 30]
mass_g: 20
appearance: {colors_bgr: [[40, 160, 60]]}
friction: 0.5
damage: {max_pad_force_n: 10}
placement: {x_mm: [-2, 2]}
"""


def test_a_good_file_loads(tmp_path):
    spec = load_object_file(_write(tmp_path, "thing", GOOD))
    assert spec.size_mm == (40.0, 40.0, 30.0) and spec.placement.x_mm == (-2.0, 2.0)


def test_unknown_key_and_shape_give_positions_and_near_misses(tmp_path):
    text = GOOD.replace("shape: box", "shape: elipsoid").replace("friction: 0.5", "fricton: 0.5")
    p = _write(tmp_path, "thing", text)
    with pytest.raises(ObjectFileError) as e:
        load_object_file(p)
    msg = str(e.value)
    assert f"{p}:2:8 shape must be one of box, ellipsoid" in msg and "(did you mean 'ellipsoid'?)" in msg
    assert f"{p}:6:1 unknown key 'fricton' (did you mean 'friction'?)" in msg


def test_hand_coloured_object_is_refused(tmp_path):
    p = _write(tmp_path, "thing", GOOD.replace("[40, 160, 60]", "[200, 70, 20]"))
    with pytest.raises(ObjectFileError, match=r"thing.yaml:5:\d+ colour \[200, 70, 20\] .* falls in the "
                                              r"hand's HSV range"):
        load_object_file(p)


def test_yaml_exponent_without_sign_gets_a_hint(tmp_path):
    p = _write(tmp_path, "thing", GOOD + "young_pa: 1.5e4\n")
    with pytest.raises(ObjectFileError, match=r"thing.yaml:9:11 'young_pa' must be a number \(Pa\), "
                                              r"got '1.5e4' \(YAML reads 1.5e4 as text"):
        load_object_file(p)


def test_ranges_and_rigid_only_keys(tmp_path):
    text = GOOD.replace("mass_g: 20", "mass_g: -1").replace("{x_mm: [-2, 2]}", "{x_mm: [3, 1]}")
    text += "yield_strain: 0.1\n"
    with pytest.raises(ObjectFileError) as e:
        load_object_file(_write(tmp_path, "thing", text))
    msg = str(e.value)
    assert "'mass_g' must be above 0 g, got -1 g" in msg
    assert "'placement.x_mm' low 3 mm is above high 1 mm" in msg
    assert "'yield_strain' needs 'young_pa' (a rigid object has none)" in msg


def test_name_must_match_the_file_and_unknown_object(tmp_path):
    with pytest.raises(ObjectFileError, match="name 'thing' must equal the file name 'other'"):
        load_object_file(_write(tmp_path, "other", GOOD))
    with pytest.raises(ObjectFileError, match=r"no such object in the catalogue \(did you mean 'sausage'\?\)"):
        load_object("sausag")


def test_yaml_syntax_error_is_an_object_file_error(tmp_path):
    with pytest.raises(ObjectFileError, match=r"thing.yaml:\d+:\d+ YAML syntax error"):
        load_object_file(_write(tmp_path, "thing", "name: [thing\n"))
