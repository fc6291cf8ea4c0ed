"""Domain randomisation: deterministic per seed, within its amounts, off means the file's values
and today's frames, and ground truth judges with the drawn limits."""

from __future__ import annotations

import numpy as np
import pytest

from drivers.cell import load_cell_config
from drivers.sim.catalogue import in_hand_range, load_object
from drivers.sim.cell import make_sim_cell
from drivers.sim.randomise import Randomisation, SceneJitter, parse_randomise, randomise_object
from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import CellConfigError

ON = Randomisation(enabled=True)


def test_the_same_seed_draws_the_same_values_and_another_seed_others():
    spec = load_object("sausage")
    a, rec_a = randomise_object(spec, ON, 4)
    b, rec_b = randomise_object(spec, ON, 4)
    c, _ = randomise_object(spec, ON, 5)
    assert a == b and rec_a == rec_b
    assert c != a and c.mass_g != a.mass_g


@pytest.mark.parametrize("seed", range(12))
def test_draws_stay_within_their_amounts(seed):
    spec = load_object("tofu")
    r = ON
    d, rec = randomise_object(spec, r, seed)
    for drawn, file, amount in ((d.mass_g, spec.mass_g, r.mass), (d.friction, spec.friction, r.friction),
                                (d.young_pa, spec.young_pa, r.young),
                                (d.damage.max_pad_force_n, spec.damage.max_pad_force_n, r.damage),
                                (d.damage.max_strain, spec.damage.max_strain, r.damage)):
        assert file * (1 - amount) <= drawn <= file * (1 + amount)
    for drawn, file in zip(d.size_mm, spec.size_mm, strict=True):
        assert file * (1 - r.size) <= drawn <= file * (1 + r.size)
    assert d.size_mm[0] == d.size_mm[1], "the 50 x 50 mm tofu stays square"
    assert rec["max_pad_force_n"] == {"file": spec.damage.max_pad_force_n, "drawn": d.damage.max_pad_force_n}
    assert not any(in_hand_range(c) for c in d.appearance.colors_bgr)
    assert (d.name, d.shape, d.placement, d.yield_strain) == (spec.name, spec.shape, spec.placement, spec.yield_strain)


def test_sizes_stay_between_the_open_fingers():
    spec = load_object("hamburger_steak")
    wide = spec.__class__(**{**spec.__dict__, "size_mm": (90.0, 90.0, 20.0)})
    for seed in range(20):
        d, _ = randomise_object(wide, Randomisation(enabled=True, size=0.3), seed)
        assert d.size_mm[0] <= 90.0


def test_a_rigid_item_draws_no_modulus_or_strain():
    d, rec = randomise_object(load_object("egg"), ON, 0)
    assert d.young_pa is None and d.damage.max_strain is None
    assert "young_pa" not in rec and "max_strain" not in rec


def test_camera_noise_is_deterministic_per_frame_and_off_at_zero_sigma():
    img = np.full((6, 8, 3), 120, dtype=np.uint8)
    j = SceneJitter(seed=3, rgb_noise_sigma=4.0)
    assert np.array_equal(j.noisy(img, 5), j.noisy(img, 5))
    assert not np.array_equal(j.noisy(img, 5), j.noisy(img, 6))
    assert j.noisy(img, 5).dtype == np.uint8 and abs(float(j.noisy(img, 5).mean()) - 120) < 3
    assert SceneJitter(seed=3).noisy(img, 5) is img


def test_the_config_section_and_its_mistakes():
    r, problems = parse_randomise(None, "cell.yaml")
    assert r == Randomisation() and not r.enabled and not problems
    section = yamlsafe.load_text("randomise: {enabled: true, mass: 0.3, sizes: 0.1, lighting: 2}\n", "cell.yaml")
    r, problems = parse_randomise(section["randomise"], "cell.yaml")
    messages = [str(p) for p in problems]
    assert "cell.yaml:1:39 unknown key 'randomise.sizes' (did you mean 'size'?)" in messages
    assert "cell.yaml:1:61 randomise.lighting must be a number in [0, 0.9] (relative), got 2" in messages
    r, problems = parse_randomise({"enabled": True, "mass": 0.3}, "cell.yaml")
    assert r.enabled and r.mass == 0.3 and r.friction == 0.2 and not problems


def test_the_default_sim_cell_has_it_off_with_the_documented_amounts():
    config = load_cell_config("sim")
    assert parse_randomise(config["randomise"], "sim.yaml") == (Randomisation(), [])
    bad = dict(config, randomise={"enabled": "yes"})
    with pytest.raises(CellConfigError, match=r"randomise\.enabled must be true or false, got 'yes'"):
        make_sim_cell(bad)


def _first_frames(cell, n: int = 3) -> list[bytes]:
    cell.camera.start()
    cell.feeder.request_object()
    out = [cell.camera.read(1.0).color_bgr.tobytes() for _ in range(n)]
    return out


def test_off_means_the_files_values_and_the_same_frames_as_without_the_section():
    config = load_cell_config("sim")
    without = {k: v for k, v in config.items() if k != "randomise"}
    plain = make_sim_cell(without, object="strawberry", seed=2)
    off = make_sim_cell(config, object="strawberry", seed=2, randomise=False)
    try:
        assert off.truth.world.spec == plain.truth.world.spec == load_object("strawberry")
        assert _first_frames(off) == _first_frames(plain)
        assert off.truth.world.placement == plain.truth.world.placement
        assert "randomised" not in off.truth.ground_truth()
    finally:
        off.close()
        plain.close()


def test_on_keeps_the_placement_and_records_the_draws():
    config = load_cell_config("sim")
    off = make_sim_cell(config, object="sausage", seed=6)
    on = make_sim_cell(config, object="sausage", seed=6, randomise=True)
    try:
        off_frames, on_frames = _first_frames(off, 1), _first_frames(on, 1)
        assert on.truth.world.placement == off.truth.world.placement, "a random stream of its own"
        assert on_frames != off_frames
        drawn = on.truth.ground_truth()["randomised"]
        assert drawn["seed"] == 6 and drawn["mass_g"]["file"] == 47.0
        assert drawn["mass_g"]["drawn"] == on.truth.world.spec.mass_g != 47.0
        assert set(drawn["lighting"]) == {"scale", "tilt_deg", "azimuth_deg"} and drawn["rgb_noise_sigma"] == 2.0
        assert on.config["randomise"]["enabled"] is True and off.config["randomise"]["enabled"] is False
    finally:
        off.close()
        on.close()


def test_ground_truth_judges_with_the_drawn_damage_limit():
    config = load_cell_config("sim")
    seed = next(s for s in range(50) if randomise_object(load_object("tofu"), ON, s)[0].damage.max_pad_force_n < 5.5)
    cell = make_sim_cell(config, object="tofu", seed=seed, randomise=True)
    try:
        limit = cell.truth.world.spec.damage.max_pad_force_n
        assert limit < 5.5 < load_object("tofu").damage.max_pad_force_n
        cell.camera.start()
        cell.feeder.request_object()
        cell.camera.read(1.0)
        tracker = cell.truth.world.truth
        tracker.peak_force_n["left"] = 5.6   # under the file's 6 N, over the drawn limit
        truth = cell.truth.ground_truth()
        assert truth["damaged"] and f"left pad force 5.60 N over the limit {limit:g} N" in truth["damage"]
    finally:
        cell.close()


def test_items_of_one_seed_draw_independently():
    tofu, _ = randomise_object(load_object("tofu"), ON, 3)
    puff, _ = randomise_object(load_object("cream_puff"), ON, 3)
    assert tofu.mass_g / load_object("tofu").mass_g != puff.mass_g / load_object("cream_puff").mass_g
