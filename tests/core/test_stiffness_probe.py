"""stiffness_probe: the probe's steps, fit and result on an ideal hand, without a tree."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import pytest

from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.calibration import HandCalibration
from vfgrasp_bt.core.probe_geometry import ItemDims
from vfgrasp_bt.core.stiffness_probe import (
    HandCompliance,
    ProbeSettings,
    StiffnessEstimate,
    StiffnessProbe,
    hand_compliance,
)

TRAVEL = 60.0       # mm per closure per finger
CONTACT = 0.3       # the closure at which the pads touch the item
ITEM = ItemDims(50.0, 50.0, 40.0)
SETTINGS = ProbeSettings(step=0.006, approach_step=0.01, max_approach_mm=20.0, min_step=0.0003, load_n=0.2,
                         min_samples=5, max_steps=40, probe_force_n=1.5, max_deformation_mm=4.0, max_strain=0.08,
                         deformation="travel", image_check_px=0.0, min_r2=0.85, max_relative_stderr=0.2,
                         resolution_mm=0.05, soft_below_pa=6.0e4, hard_from_pa=1.0e6, modulus_model="block",
                         pad_width_mm=20.0, pad_length_mm=40.0)


def hooke(k: float) -> Callable[[float], float]:
    return lambda compression_mm: k * compression_mm


def run(law: Callable[[float], float], start: float = CONTACT, settings: ProbeSettings = SETTINGS,
        gap: Callable[[float], float] | None = None, pressed: bool = False, max_samples: int = 400):
    """Probe an item whose pads first touch at CONTACT with an ideal hand (the fingers sit at the
    probe's target; `pressed`: the pads feel `law` even before they touch): returns the probe and
    its last step."""
    probe = StiffnessProbe(settings, {"left": start, "right": start}, TRAVEL, "parameter")

    def sample():
        present = dict(probe.target)
        compression = sum(max(0.0, c - CONTACT) for c in present.values()) * TRAVEL
        force = law(compression) if compression > 0 or pressed else 0.0
        probe.record(present, {"left": force, "right": force}, None, None if gap is None else gap(compression))

    sample()
    for _ in range(max_samples):
        sample()
        step = probe.next_step(ITEM.width_mm)
        if step.kind != "step":
            return probe, step
    raise AssertionError("the probe did not end")


def test_a_hookean_item_is_fitted_and_classified():
    probe, step = run(hooke(0.5))
    assert step.kind == "finish" and step.reason.startswith("probe force ")
    fit = probe.assess()
    assert fit.accepted is not None and not fit.refused and fit.corrects_hand
    est = probe.estimate(fit, ITEM)
    assert est.accepted and est.stiffness_n_per_mm == pytest.approx(0.5, rel=1e-9) and est.bound is False
    assert est.modulus_pa == pytest.approx(0.5 * 50 / (20 * 40) * 1e6) and est.klass == "soft"
    assert est.r2 == pytest.approx(1.0) and est.samples == sum(k for _, _, k in est.curve)
    assert est.peak_force_n >= 1.5 and est.peak_pad_n == est.peak_force_n
    assert (est.travel_mm_per_closure, est.travel_from, est.stop) == (TRAVEL, "parameter", step.reason)
    assert est.summary == f"soft: k 0.5 N/mm, E ~ {est.modulus_pa:.3g} Pa"
    assert est.mass_g == ITEM.mass_g and est.geometry == "nominal"


def test_a_very_soft_item_stops_at_the_deformation_limit():
    probe, step = run(hooke(0.05))
    assert step.reason.startswith("probe deformation ")
    est = probe.estimate(probe.assess(), ITEM)
    assert est.deformation_mm <= 4.0 + 2 * 0.006 * TRAVEL and est.stiffness_n_per_mm == pytest.approx(0.05)


def test_a_rigid_item_takes_smaller_steps_and_is_hard():
    probe, _ = run(hooke(100.0))
    assert probe.step < SETTINGS.step, "the overshoot shrank the step"
    est = probe.estimate(probe.assess(), ITEM)
    assert est.klass == "hard" and est.bound is True and 10.0 < est.stiffness_n_per_mm <= 100.0


def test_pads_pressing_at_contact_are_backed_off_and_the_travel_counts_from_there():
    probe, _ = run(hooke(0.5), start=CONTACT + 0.02)
    assert probe.backoff > 0 and probe.contact["left"] < CONTACT + 0.02
    assert probe.estimate(probe.assess(), ITEM).stiffness_n_per_mm == pytest.approx(0.5, rel=1e-6)


def test_refusals_say_why():
    _, step = run(lambda d: 2.0, start=CONTACT + 0.02, pressed=True)   # the force never falls
    assert step.kind == "refuse" and step.reason.startswith("the force stays at 2.00 N after opening ")
    probe, step = run(lambda d: 0.0)
    assert step.kind == "refuse"
    assert step.reason.startswith("no force felt within 2") and "mm of closing after the visual contact" in step.reason
    est = probe.refusal(step.reason, ITEM)
    assert not est.accepted and est.klass is None and est.samples == len(probe.samples)
    assert est.peak_pad_n is None and not any(k for _, _, k in est.curve)


def test_a_poor_fit_is_refused_with_its_fitted_samples_marked():
    probe, _ = run(lambda d: 0.6 if d < 1.0 else 1.0, settings=dataclasses.replace(SETTINGS, probe_force_n=10.0))
    fit = probe.assess()
    assert fit.accepted is None and fit.refused.startswith("poor Hooke's-law fit: R^2 ")
    est = probe.estimate(fit, ITEM)
    assert est.refused == fit.refused and any(k for _, _, k in est.curve) and est.peak_pad_n == pytest.approx(1.0)


def test_width_measure_needs_a_width_for_every_loaded_sample():
    probe, _ = run(hooke(0.5), settings=dataclasses.replace(SETTINGS, deformation="width"))
    fit = probe.assess()
    assert fit.refused == "the object's width from depth is not available for every loaded sample"
    assert probe.estimate(fit, ITEM).curve == (), "no sample was measured"


def test_image_check_overrules_a_refused_travel_fit_when_the_pads_did_not_close():
    checked = dataclasses.replace(SETTINGS, image_check_px=1.0, probe_force_n=1.0)

    def law(d: float) -> float:
        return min(3.0 * d, 0.6) + 0.05 * d   # rigid at first, then the item moves in the grip

    probe, _ = run(law, settings=checked, gap=lambda d: 40.0)
    assert len(probe.gaps) == len(probe.samples)
    fit = probe.assess(mm_per_px=0.5)
    assert fit.overruled.startswith("poor Hooke's-law fit") and fit.check_mm == 0.5 and not fit.corrects_hand
    est = probe.estimate(fit, ITEM)
    assert est.klass == "hard" and est.bound and 0.2 < est.yield_force_n < 1.0
    assert est.summary.endswith(f", moved in the grip from {est.yield_force_n:.2f} N")
    assert probe.assess().refused, "without the image's scale the fit stands refused"
    closing, _ = run(law, settings=checked, gap=lambda d: 40.0 - d)
    assert closing.assess(mm_per_px=0.5).refused, "the image saw the pads close"


def test_the_hand_compliance_comes_off_and_an_item_like_the_hand_is_hard():
    probe, _ = run(hooke(0.5))
    fit = probe.assess()
    soft = probe.estimate(fit, ITEM, HandCompliance(5.0 * TRAVEL, 0.1))
    assert soft.hand_n_per_mm == pytest.approx(5.0) and soft.measured_n_per_mm == pytest.approx(0.5)
    assert soft.stiffness_n_per_mm == pytest.approx(1.0 / (1.0 / 0.5 - 1.0 / 5.0))
    like_hand = probe.estimate(fit, ITEM, HandCompliance(0.52 * TRAVEL, 0.6))
    assert like_hand.bound and like_hand.klass == "hard" and like_hand.modulus_pa < 6.0e4


def test_invalid_class_bounds_refuse():
    probe, _ = run(hooke(0.5), settings=dataclasses.replace(SETTINGS, soft_below_pa=2e6))
    est = probe.estimate(probe.assess(), ITEM)
    assert est.refused.startswith("class bounds must satisfy 0 < soft_below_pa")


def test_hand_compliance_from_the_parameter_or_the_calibration():
    cal = HandCalibration(25.0, 90.0, 0.3, (0.2, 1.0))
    assert hand_compliance(30.0, -1.0, cal) == HandCompliance(30.0, 0.0)
    assert hand_compliance(0.0, -1.0, cal) == HandCompliance(90.0, 0.3)
    assert hand_compliance(0.0, 0.5, cal) == HandCompliance(90.0, 0.5)
    assert hand_compliance(0.0, -1.0, None) is None
    assert hand_compliance(0.0, -1.0, dataclasses.replace(cal, hand_n_per_closure=0.0)) is None


def test_the_estimate_is_the_blackboard_value():
    assert K.SCHEMA[K.STIFFNESS].resolve_type() is StiffnessEstimate
    est = StiffnessEstimate(50.0, 50.0, 40.0, 52.4, refused="no force")
    assert not est.accepted and est.stiffness_n_per_mm is None and est.curve == ()
    assert np.isclose(ITEM.mass_g, 50 * 50 * 40 / 1000 * np.pi / 6)
