"""sim.yaml validation (file:line errors) and overrides of object and seed."""

from __future__ import annotations

import pytest

from drivers.cell import load_cell_config, make_cell
from drivers.sim.cell import make_sim_cell
from vfgrasp_bt.core.errors import CellConfigError


def _config(tmp_path, text):
    p = tmp_path / "cell.yaml"
    p.write_text("kind: sim\n" + text)
    return load_cell_config(p), p


def test_default_cell_builds_with_the_configured_object():
    cell = make_cell("sim")
    try:
        assert cell.config["object"] == "sausage"
        assert cell.camera.intrinsics.width == 424 and cell.camera.intrinsics.height == 240
        assert cell.clock.now() == 0.0
    finally:
        cell.close()


def test_object_and_seed_override_without_editing(tmp_path):
    cell = make_sim_cell(load_cell_config("sim"), object="tofu", seed=5)
    try:
        assert cell.config["object"] == "tofu" and cell.config["seed"] == 5
    finally:
        cell.close()


def test_bad_values_name_their_line(tmp_path):
    config, p = _config(tmp_path, "resolution: 800x600\nfps: 31\nseed: -1\nobjekt: tofu\n")
    with pytest.raises(CellConfigError) as e:
        make_sim_cell(config)
    msg = str(e.value)
    assert f"{p}:2:13 resolution must be one of 424x240, 640x480, 848x480, got '800x600'" in msg
    assert f"{p}:3:6 fps must be one of 6, 15, 30, 60, 90, got 31" in msg
    assert f"{p}:4:7 seed must be a non-negative integer, got -1" in msg
    assert f"{p}:5:1 unknown key 'objekt' (did you mean 'object'?)" in msg


def test_unknown_object_points_at_the_config_line(tmp_path):
    config, p = _config(tmp_path, "object: tofo\n")
    with pytest.raises(CellConfigError, match=rf"{p}:2:9 no such object in the catalogue "
                                              r"\(did you mean 'tofu'\?\)"):
        make_sim_cell(config)


def test_depth_noise_options(tmp_path):
    config, _ = _config(tmp_path, "depth_noise: {sigma_mm_at_1m: 2.0, hole_fraction: 0.9}\n")
    with pytest.raises(CellConfigError, match=r"depth_noise.hole_fraction must be a number in \[0, 0.5\]"):
        make_sim_cell(config)
    config, _ = _config(tmp_path, "depth_noise: {sigma_mm_at_1m: 5.0, hole_fraction: 0.05, edge_holes: true}\n")
    cell = make_sim_cell(config, object="egg")
    try:
        cell.camera.start()
        f1 = cell.camera.read(1.0)
        clean = cell.truth.world.render()[1]
        holes = (f1.depth == 0) & (clean > 0.05)
        assert 0.03 < holes.mean() < 0.2
        valid = (f1.depth > 0) & (clean > 0.05)
        err = f1.depth_m()[valid] - clean[valid]
        assert 0.0 < err.std() < 0.005
    finally:
        cell.close()


def _placed(config, seed: int = 0) -> dict[str, float]:
    cell = make_sim_cell(config, object="potato_chip", seed=seed)
    try:
        cell.feeder.request_object()
        return dict(cell.feeder.world.placement)
    finally:
        cell.close()


def test_placement_offset_is_added_to_the_drawn_placement(tmp_path):
    plain, _ = _config(tmp_path, "")
    drawn = _placed(plain, seed=3)
    config, _ = _config(tmp_path, "placement_offset_mm: [12, -7.5]\n")
    shifted = _placed(config, seed=3)
    # same draw (same seed, first feed), plus the fixed offset in the hand's frame (r = 0: world axes)
    assert shifted["dx_mm"] == pytest.approx(drawn["dx_mm"] + 12.0)
    assert shifted["dy_mm"] == pytest.approx(drawn["dy_mm"] - 7.5)
    assert shifted["x_mm"] == pytest.approx(drawn["x_mm"] + 12.0)
    assert shifted["y_mm"] == pytest.approx(drawn["y_mm"] - 7.5)
    assert shifted["dyaw_deg"] == pytest.approx(drawn["dyaw_deg"])


_BAD_VALUES = [("placement_offset_mm", v, "placement_offset_mm must be [dx, dy] with numbers in [-50, 50] mm, got ")
               for v in ("[12]", "[0, 60]", "[a, 1]", "7", "[true, 0]", "[.nan, 0]")]
_BAD_VALUES += [("flex_min_vertices", v, "flex_min_vertices must be an integer in [4, 8], got ")
                for v in ("3", "9", "5.5", "true", "six")]
_BAD_VALUES += [("contact_floor_mass_g", v, "contact_floor_mass_g must be a number in [0, 1000] g")
                for v in ("-1", "2000", "true", "light", ".nan")]


@pytest.mark.parametrize(("key", "value", "message"), _BAD_VALUES)
def test_a_bad_value_names_its_file_line_and_key(tmp_path, key, value, message):
    config, p = _config(tmp_path, f"seed: 1\n{key}: {value}\n")
    with pytest.raises(CellConfigError) as e:
        make_sim_cell(config)
    assert f"{p}:3:{len(key) + 3} {message}" in str(e.value)


def _world(cell_name, obj):
    """The simulated world a built-in cell builds for `obj` (its model and scene), closed after."""
    from drivers.cell import load_cell_config as load

    cell = make_sim_cell(load(cell_name), object=obj, seed=0)
    try:
        return cell.closers[0].__self__
    finally:
        cell.close()


def test_the_measurement_cell_meshes_small_soft_items_finer():
    counts = {name: _world(name, "strawberry").scene.flex_min_vertices for name in ("sim", "sim_848")}
    assert counts == {"sim": 4, "sim_848": 6}


def test_the_measurement_cell_stiffens_only_light_items_contacts():
    assert "solimp" not in _world("sim", "potato_chip").xml
    assert "solimp" in _world("sim_848", "potato_chip").xml
    assert "solimp" not in _world("sim_848", "toy_cake").xml
