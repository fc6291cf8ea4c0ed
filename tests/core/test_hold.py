"""hold: the hold force a stiffness estimate allows, and force_hold's target policy, without a tree."""

from __future__ import annotations

import dataclasses
import math

import pytest

from vfgrasp_bt.core import stiffness as S
from vfgrasp_bt.core.hold import (
    CARRY_SPARE_PARAMS,
    HOLD_CHOICE_PARAMS,
    HoldRules,
    PresentGrip,
    TargetPolicy,
    choose_or_explain,
    hold_plan,
    hold_target,
    probe_peak_n,
    refused_slope_n_per_mm,
    rise_ceiling,
)
from vfgrasp_bt.core.stiffness_probe import StiffnessEstimate

DEFAULTS = {p.name: p.default for p in HOLD_CHOICE_PARAMS}
LIMITED = HoldRules.from_params(DEFAULTS)
UNLIMITED = HoldRules.from_params({p.name: p.default for p in CARRY_SPARE_PARAMS})
CARRY_20G = 1.5 * 0.02 * (9.81 + 8.0) / (2 * 0.3)   # 0.89 N


def accepted(k: float, width_mm: float = 50.0, mass_g: float = 20.0, **fields) -> StiffnessEstimate:
    return StiffnessEstimate(width_mm=width_mm, depth_mm=50.0, height_mm=40.0, mass_g=mass_g,
                             stiffness_n_per_mm=k, klass="soft", **fields)


def refused(reason: str = "poor fit", mass_g: float = 20.0, **fields) -> StiffnessEstimate:
    return StiffnessEstimate(width_mm=50.0, depth_mm=50.0, height_mm=40.0, mass_g=mass_g, refused=reason, **fields)


def policy(**given) -> TargetPolicy:
    return TargetPolicy(**{"target_n": 0.0, "fallback": "fail", "infeasible": "fail", "grip_force": "each", **given})


def test_rules_take_the_declared_parameters_and_default_to_no_limit():
    assert {f.name for f in dataclasses.fields(HoldRules)} == set(DEFAULTS)
    assert (LIMITED.max_force_n, LIMITED.yield_share) == (12.0, 0.8)
    assert (UNLIMITED.max_force_n, UNLIMITED.yield_share) == (math.inf, None)
    assert LIMITED.mass_for(None) == 0.0 and LIMITED.mass_for(accepted(0.5)) == 20.0
    assert dataclasses.replace(LIMITED, mass_g=55.0).mass_for(accepted(0.5)) == 55.0
    assert LIMITED.carry_n(20.0) == pytest.approx(CARRY_20G)


def test_plan_allowance_is_the_tighter_of_strain_and_millimetres():
    assert hold_plan(accepted(0.5), LIMITED).allowed_mm == pytest.approx(0.06 * 50)
    tight = dataclasses.replace(LIMITED, allowed_deformation_mm=1.0)
    assert hold_plan(accepted(0.5), tight).allowed_mm == 1.0
    assert hold_plan(accepted(0.5, width_mm=0.0), tight).allowed_mm == 1.0
    with pytest.raises(ValueError, match="the object's width is unknown; set allowed_deformation_mm"):
        hold_plan(accepted(0.5, width_mm=0.0), LIMITED)
    with pytest.raises(ValueError, match="the object's mass is unknown; set mass_g"):
        hold_plan(accepted(0.5, mass_g=0.0), LIMITED)


def test_plan_limit_is_the_hand_or_a_share_of_the_yield_force():
    assert hold_plan(accepted(5.0), LIMITED).limit_n == 12.0
    assert hold_plan(accepted(5.0, yield_force_n=0.5), LIMITED).limit_n == pytest.approx(0.4)
    assert hold_plan(accepted(5.0, yield_force_n=0.1), LIMITED).limit_n == pytest.approx(0.4), "min_force_n"
    assert hold_plan(accepted(5.0, yield_force_n=0.5), UNLIMITED).limit_n == math.inf
    # met at the grasp height a finger travelling past contact pushed the item along: no cap
    assert hold_plan(accepted(5.0, yield_force_n=0.5), LIMITED, wedges=False).limit_n == 12.0


def test_a_slip_may_raise_the_hold_to_the_deformation_limit_or_the_hand_limit():
    # 0.5 N/mm over 6 % of 50 mm: 1.5 N; a hard item's bound: 20 N/mm x 3 mm = 60 N, the hand's 12 N
    assert rise_ceiling(accepted(0.5), LIMITED, PresentGrip()) == pytest.approx(1.5)
    assert rise_ceiling(accepted(20.0, bound=True), LIMITED, PresentGrip()) == 12.0
    assert rise_ceiling(accepted(0.5), LIMITED, PresentGrip(least_n=2.4, squeezed=True)) == pytest.approx(2.4)
    assert rise_ceiling(accepted(0.5), LIMITED, PresentGrip(least_n=2.4)) == pytest.approx(1.5), "not a squeeze's"
    wedged = accepted(20.0, bound=True, yield_force_n=1.0)
    assert rise_ceiling(wedged, LIMITED, PresentGrip()) == pytest.approx(0.8)
    assert rise_ceiling(wedged, LIMITED, PresentGrip(met_low=False)) == 12.0
    # a refused probe's slope (0.5 N/mm) over the allowance; without one, the hand's limit
    curve = ((0.0, 0.1, 1), (1.0, 0.6, 1), (2.0, 1.1, 1), (3.0, 1.6, 1))
    assert rise_ceiling(refused(curve=curve), LIMITED, PresentGrip()) == pytest.approx(1.5)
    assert rise_ceiling(refused(), LIMITED, PresentGrip()) == 12.0
    assert rise_ceiling(None, LIMITED, PresentGrip()) == 12.0


def test_every_target_but_a_given_one_may_rise_to_the_ceiling():
    present = hold_target(refused(), LIMITED, policy(fallback="present"), PresentGrip(least_n=1.2))
    assert (present.target_n, present.max_n) == (1.2, 12.0)
    chosen = hold_target(accepted(0.5), LIMITED, policy(), PresentGrip())
    assert chosen.max_n == pytest.approx(1.5)
    given = hold_target(accepted(0.5), LIMITED, policy(target_n=1.0), PresentGrip())
    assert given.max_n == 1.0


def test_choose_names_the_yield_force_when_it_limits():
    item = accepted(5.0, yield_force_n=0.5)
    with pytest.raises(S.NoFeasibleForce) as e:
        choose_or_explain(hold_plan(item, LIMITED), item, LIMITED)
    assert str(e.value).endswith("but the probe saw the item move in the grip at 0.50 N: it is held at most "
                                 "0.40 N (0.8 of that)")
    hold = choose_or_explain(hold_plan(item, UNLIMITED), item, UNLIMITED)
    assert hold.force_n == pytest.approx(CARRY_20G)


def test_probe_peak_of_a_record_without_a_curve_is_unknown():
    assert probe_peak_n(None) is None and probe_peak_n(refused("no force")) is None
    assert probe_peak_n(refused(curve=((0.0, 0.2, 0), (0.1, 0.7, 1)))) == pytest.approx(0.7)
    # a servo on the larger pad reading compares the probe's largest single-pad reading (one finger
    # touching the item off its sensing pad halves the mean)
    probe = refused(curve=((0.0, 0.2, 0), (0.1, 0.4, 1)), peak_pad_n=0.8)
    assert probe_peak_n(probe, "max") == pytest.approx(0.8)
    assert probe_peak_n(probe, "each") == pytest.approx(0.4)
    assert probe_peak_n(refused(curve=((0.1, 0.4, 1),)), "max") == pytest.approx(0.4)  # not recorded: the mean


def test_refused_slope_fits_the_fitted_rows_only():
    curve = ((0.0, 0.3, 0), (0.0, 0.1, 1), (1.0, 0.6, 1), (2.0, 1.1, 1), (3.0, 1.6, 1))   # 0.5 N/mm
    assert refused_slope_n_per_mm(refused(curve=curve)) == pytest.approx(0.5)
    assert refused_slope_n_per_mm(refused(curve=curve[:3])) is None, "too few fitted samples"
    assert refused_slope_n_per_mm(accepted(0.5, curve=curve)) is None, "an accepted fit gives k itself"
    assert refused_slope_n_per_mm(refused(curve=((1.0, 0.6, 1),) * 3)) is None, "no deformation range"
    assert refused_slope_n_per_mm(refused(curve=((0.0, 1.0, 1), (1.0, 0.5, 1), (2.0, 0.1, 1)))) is None
    assert refused_slope_n_per_mm(None) is None


def test_a_given_target_is_held_within_the_hand_limit():
    given = hold_target(None, LIMITED, policy(target_n=3.0), PresentGrip())
    assert (given.target_n, given.max_n, given.notices) == (3.0, 3.0, ())
    chosen = hold_target(None, LIMITED, policy(target_n=30.0), PresentGrip())
    assert (chosen.target_n, chosen.max_n, chosen.notices) == (12.0, 12.0, ())


def test_the_target_from_an_estimate_carries_and_says_so():
    chosen = hold_target(accepted(0.5), LIMITED, policy(), PresentGrip())
    assert chosen.target_n == pytest.approx(CARRY_20G) and chosen.max_n == pytest.approx(1.5)
    (notice,) = chosen.notices
    assert notice.kind == "force_target"
    assert notice.message == "0.89 N per finger (carry needs 0.89 N, deformation allows 1.50 N)"
    assert notice.values == {"target_n": 0.891, "carry_min_n": 0.891, "deform_max_n": 1.5,
                             "predicted_deformation_mm": 1.781}


def test_infeasible_spare_holds_at_the_deformation_limit():
    heavy = accepted(0.5, mass_g=200.0)
    with pytest.raises(S.NoFeasibleForce):
        hold_target(heavy, LIMITED, policy(), PresentGrip())
    chosen = hold_target(heavy, LIMITED, policy(infeasible="spare"), PresentGrip())
    assert (chosen.target_n, chosen.max_n) == (pytest.approx(1.5), pytest.approx(1.5))
    assert [n.kind for n in chosen.notices] == ["force_infeasible", "force_target"]
    assert chosen.notices[0].message.endswith("; holding at 1.50 N")
    assert chosen.notices[1].values["carry_min_n"] is None


def test_infeasible_present_keeps_the_grip_capped_unless_a_squeeze_decided_it():
    heavy = accepted(0.5, mass_g=200.0)
    present = policy(infeasible="present")
    capped = hold_target(heavy, LIMITED, present, PresentGrip(least_n=2.4))
    assert (capped.target_n, capped.max_n) == (pytest.approx(1.5), pytest.approx(1.5))
    assert ", capped at 1.50 N (no grip force fits" in capped.notices[0].message
    squeezed = hold_target(heavy, LIMITED, present, PresentGrip(least_n=2.4, squeezed=True))
    assert (squeezed.target_n, squeezed.max_n) == (pytest.approx(2.4), pytest.approx(2.4))
    none = hold_target(heavy, LIMITED, present, PresentGrip(least_n=0.1))
    assert none.target_n == pytest.approx(1.5)
    assert none.notices[0].kind == "force_infeasible" and none.notices[0].message.endswith("no grip to hold: "
                                                                                          "holding at 1.50 N")


def test_fallback_present_takes_a_handed_target_then_the_measured_grip():
    handed = hold_target(refused(), LIMITED, policy(fallback="present"), PresentGrip(handed_target_n=0.7, least_n=1.2))
    assert handed.target_n == 0.7 and "the grip held just before (no stiffness: poor fit)" in handed.notices[0].message
    measured = hold_target(refused(), LIMITED, policy(fallback="present"), PresentGrip(least_n=1.2))
    assert measured.target_n == 1.2 and measured.notices[0].values == {"target_n": 1.2, "present_n": 1.2}


def test_fallback_present_raises_a_weak_grip_towards_carrying_up_to_the_probed_force():
    probe = refused(mass_g=55.0, curve=((0.0, 0.05, 1), (1.0, 1.1, 1)))
    five = dataclasses.replace(LIMITED, accel_m_s2=5.0)
    chosen = hold_target(probe, five, policy(fallback="present"), PresentGrip(least_n=0.6))
    assert chosen.target_n == pytest.approx(1.1) and "raised to 1.10 N" in chosen.notices[0].message


def test_fallback_carry_never_exceeds_what_a_refused_probe_pressed():
    probe = refused(mass_g=98.0, curve=((0.0, 0.05, 1), (1.0, 0.95, 1)))
    five = dataclasses.replace(LIMITED, accel_m_s2=5.0)
    chosen = hold_target(probe, five, policy(fallback="present"), PresentGrip(least_n=0.1))
    assert chosen.target_n == pytest.approx(0.95)
    (notice,) = chosen.notices
    assert "capped at the 0.95 N the probe pressed it with" in notice.message
    assert notice.values["carry_min_n"] == pytest.approx(3.636, abs=0.01) and notice.values["probe_peak_n"] == 0.95
    light = hold_target(refused(curve=((0.0, 5.0, 1),)), LIMITED, policy(fallback="carry"), PresentGrip())
    assert light.target_n == pytest.approx(CARRY_20G)


def test_no_target_without_an_estimate_or_a_mass_says_why():
    with pytest.raises(ValueError) as e:
        hold_target(None, LIMITED, policy(fallback="carry"), PresentGrip())
    assert str(e.value) == ("no force target: give target_n or estimate the stiffness first (no stiffness "
                            "estimate on the blackboard)")
    with pytest.raises(ValueError, match=r"first \(poor fit\)"):
        hold_target(refused(), LIMITED, policy(), PresentGrip(least_n=2.0))
