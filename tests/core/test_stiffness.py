"""Hooke fit, refusal, modulus, classes and the hold-force choice."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vfgrasp_bt.core import stiffness as S


def test_fit_recovers_a_line_with_its_quality():
    d = np.linspace(0.0, 4.0, 9)
    f = 0.5 * d + 0.1 + np.random.default_rng(0).normal(0, 0.01, d.size)
    fit = S.fit_hooke(d, f)
    assert fit.stiffness_n_per_mm == pytest.approx(0.5, rel=0.02)
    assert fit.offset_n == pytest.approx(0.1, abs=0.02)
    assert fit.r2 > 0.999 and fit.residual_rms_n < 0.02 and fit.n_points == 9
    assert 0.99 < fit.confidence <= 1.0
    assert S.assess(fit).stiffness_n_per_mm == fit.stiffness_n_per_mm


def test_poor_fit_is_refused_with_the_numbers():
    d = np.linspace(0.0, 4.0, 8)
    f = np.array([0.6, 0.6, 1.0, 0.6, 1.0, 0.6, 1.0, 0.7])
    fit = S.fit_hooke(d, f)
    with pytest.raises(S.PoorFit, match=r"^poor Hooke's-law fit: R\^2 0\.\d\d is below 0\.85 \(residual 0\.\d\d N "
                                        r"over 8 samples\)$"):
        S.assess(fit)


@pytest.mark.parametrize(("d", "f", "message"), [
    ([0, 1, 2], [0, 1, 2], "only 3 samples, at least 4 are needed"),
    ([0, 1, 2, 3], [3, 2, 1, 0], "force did not rise with deformation (slope -1 N/mm)"),
    ([0, 0.01, 0.02, 0.03], [0.1, 0.1, 0.1, 0.1],
     "neither deformation (0.03 mm, resolution 0.05 mm) nor force (0.00 N, needs 0.3 N) changed during the squeeze"),
])
def test_refusals_say_why(d, f, message):
    with pytest.raises(S.PoorFit) as e:
        S.assess(S.fit_hooke(d, f))
    assert str(e.value) == message


def test_uncertain_slope_is_refused():
    d = [0.0, 1.0, 2.0, 3.0, 4.0]
    f = [0.0, 0.9, 0.5, 1.9, 1.2]
    with pytest.raises(S.PoorFit, match=r"R\^2|too uncertain"):
        S.assess(S.fit_hooke(d, f), S.FitCriteria(min_r2=0.0))
    with pytest.raises(S.PoorFit,
                       match=r"^stiffness too uncertain: standard error \d+ % of the slope, more than 20 %$"):
        S.assess(S.fit_hooke(d, f), S.FitCriteria(min_r2=0.0))


def test_no_deformation_but_rising_force_is_a_hard_lower_bound():
    a = S.assess(S.fit_hooke([0.0, 0.01, 0.02, 0.02], [0.0, 0.5, 1.0, 1.5]))
    assert a.bound and a.stiffness_n_per_mm == pytest.approx(1.5 / 0.05) and a.confidence == 1.0


def test_too_few_points_to_fit():
    with pytest.raises(S.PoorFit, match=r"^1 sample\(s\): a stiffness fit needs at least 2$"):
        S.fit_hooke([1.0], [1.0])


def test_modulus_from_contact_geometry_and_classes():
    g = S.contact_geometry(width_mm=50, depth_mm=60, height_mm=30, pad_width_mm=20, pad_length_mm=40)
    assert (g.contact_width_mm, g.contact_height_mm, g.area_mm2) == (20, 30, 600)
    # k = E A / L: 0.24 N/mm * 50 mm / 600 mm^2 = 0.02 MPa
    assert S.effective_modulus_pa(0.24, g) == pytest.approx(2.0e4)
    assert [S.classify(e) for e in (1e4, 2e5, 5e6)] == ["soft", "medium", "hard"]
    with pytest.raises(ValueError, match="contact geometry: height_mm must be a positive number, got 0"):
        S.contact_geometry(50, 60, 0, 20, 40)
    with pytest.raises(ValueError, match=r"class bounds must satisfy 0 < soft_below_pa \(5e\+06\) < hard_from_pa"):
        S.ClassBounds(5e6, 1e6)


def test_hold_force_carries_the_object_and_keeps_the_deformation():
    h = S.choose_hold_force(0.5, allowed_deformation_mm=5.0, mass_kg=0.05, friction=0.5, accel_m_s2=5.0)
    carry = 1.5 * 0.05 * (9.81 + 5.0) / (2 * 0.5)
    assert h.force_n == pytest.approx(carry) and h.carry_min_n == pytest.approx(carry)
    assert 2 * 0.5 * h.force_n >= 0.05 * (9.81 + 5.0)
    assert h.predicted_deformation_mm == pytest.approx(carry / 0.5) and h.predicted_deformation_mm <= 5.0
    assert h.deform_max_n == pytest.approx(2.5)
    assert S.choose_hold_force(0.5, 5.0, 0.001, 0.5, 0.0, min_force_n=0.4).force_n == 0.4


def test_no_feasible_force_is_a_clear_error():
    with pytest.raises(S.NoFeasibleForce) as e:
        S.choose_hold_force(0.1, allowed_deformation_mm=2.0, mass_kg=0.1, friction=0.2, accel_m_s2=5.0)
    assert str(e.value) == ("no grip force fits: carrying 100 g at 5 m/s^2 with friction 0.2 needs at least 5.55 N "
                            "per finger, but the allowed deformation 2.00 mm at 0.1 N/mm allows at most 0.20 N")
    with pytest.raises(S.NoFeasibleForce, match=r"but the hand can give at most 3\.00 N$"):
        S.choose_hold_force(100.0, 2.0, 0.1, 0.2, 5.0, hand_max_n=3.0)
    with pytest.raises(ValueError, match="hold force: friction must be a positive number, got 0"):
        S.choose_hold_force(1.0, 2.0, 0.1, 0.0, 5.0)


def test_mass_estimate_from_size():
    assert S.estimate_mass_g(10, 10, 10, fill=1.0) == pytest.approx(1.0)
    assert S.estimate_mass_g(50, 50, 40) == pytest.approx(100 * 50 * 40 / 1000 * math.pi / 6 / 2)


def test_series_hand_compliance_is_removed_and_a_hand_like_reading_is_hard():
    # object 2 N/mm in series with a 3 N/mm hand reads 1.2 N/mm
    c = S.remove_hand_compliance(1.2, 3.0, spread=0.2)
    assert c.stiffness_n_per_mm == pytest.approx(2.0) and c.bound is False
    hard = S.remove_hand_compliance(2.9, 3.0, spread=0.2)
    assert hard.bound is True and hard.stiffness_n_per_mm == pytest.approx(15.0)
    assert S.remove_hand_compliance(1.2, 0.0, spread=0.2).stiffness_n_per_mm == 1.2  # a rigid hand


def test_gentlest_hold_and_carry_force():
    assert S.carry_force_n(0.1, 0.5, 0.19, safety=1.0) == pytest.approx(1.0)
    assert S.gentlest_hold(0.5, 2.0, hand_max_n=8.0, min_force_n=0.4).force_n == pytest.approx(1.0)


def test_compression_at_the_contact_that_never_exceeds_the_resolution_is_hard():
    # an item riding up between converging pads: the gap at the contact grows while the force
    # rises (negative compression, a negative slope): hard, not a refused fit
    d = [0.0, -0.05, -0.1, -0.2, -0.3, -0.4]
    f = [0.2, 0.5, 0.8, 1.1, 1.4, 1.6]
    with pytest.raises(S.PoorFit, match="force did not rise"):
        S.assess(S.fit_hooke(d, f), S.FitCriteria(resolution_mm=0.05))
    a = S.assess_compression(d, f, S.FitCriteria(resolution_mm=0.05))
    assert a.bound and a.stiffness_n_per_mm == pytest.approx(1.4 / 0.05)
    assert a.fit.stiffness_n_per_mm < 0


def test_compression_beyond_the_resolution_is_fitted_as_usual():
    d = np.linspace(0.0, 1.0, 8)
    f = 0.2 + 1.5 * d
    a = S.assess_compression(d, f)
    assert not a.bound and a.stiffness_n_per_mm == pytest.approx(1.5)
    # no rise in force and no compression: neither hard nor a fit
    with pytest.raises(S.PoorFit):
        S.assess_compression([0.0, 0.01, 0.0, 0.01], [1.0, 1.01, 1.0, 1.02])


def test_punch_model_caps_the_compressed_length_for_a_long_object():
    # a patty 80 mm across pressed by 20 x 22 mm pads: the block model counts all 80 mm as
    # compressed; the punch model at most sqrt(pi A) (~37 mm); a short object is a block in both
    long = S.contact_geometry(80.0, 80.0, 22.0, pad_width_mm=20.0, pad_length_mm=40.0)
    block = S.effective_modulus_pa(1.0, long)
    punch = S.effective_modulus_pa(1.0, long, "punch")
    assert block == pytest.approx(1.0 * 80.0 / 440.0 * 1e6)
    assert punch == pytest.approx(1.0 * math.sqrt(math.pi * 440.0) / 440.0 * 1e6)
    short = S.contact_geometry(24.0, 100.0, 24.0, pad_width_mm=20.0, pad_length_mm=40.0)
    assert S.effective_modulus_pa(2.0, short, "punch") == pytest.approx(S.effective_modulus_pa(2.0, short))
    with pytest.raises(ValueError, match="modulus model must be one of block, punch"):
        S.effective_modulus_pa(1.0, short, "hertz")
