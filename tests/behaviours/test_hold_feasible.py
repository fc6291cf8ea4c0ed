"""hold_feasible: the force_hold choice as a condition, on the blackboard's stiffness estimate."""

from __future__ import annotations

import py_trees
from py_trees.common import Status

from behaviours.hold_feasible import HoldFeasible
from tests.behaviours.force_world import accepted_estimate, refused_estimate, squeeze_cell
from vfgrasp_bt.core import keys as K

BB = py_trees.blackboard.Blackboard


def check(value, **params):
    cell, _rig, _world = squeeze_cell(k_n_per_mm=0.5)
    if value is not None:
        BB.set(K.STIFFNESS, value)
    node = HoldFeasible(name="feasible", **params)
    node.setup(cell=cell)
    node.tick_once()
    return node


def test_succeeds_when_a_force_carries_and_spares():
    node = check(accepted_estimate(0.5))  # carrying 20 g needs 0.89 N; 6 % of 50 mm allows 1.5 N
    assert node.status == Status.SUCCESS
    assert node.feedback_message == "0.89 N per finger carries it; the deformation allows 1.50 N"


def test_fails_naming_the_numbers_when_none_does():
    node = check(accepted_estimate(0.5, mass_g=200.0), allowed_strain=0.15, accel_m_s2=5.0)
    assert node.status == Status.FAILURE
    assert node.feedback_message == (
        "no grip force fits: carrying 200 g at 5 m/s^2 with friction 0.3 needs at least 7.41 N per finger, "
        "but the allowed deformation 7.50 mm at 0.5 N/mm allows at most 3.75 N")


def test_the_hands_limit_and_a_hard_items_yield_force_are_left_to_force_hold():
    # a squeeze would press harder, not gentler: those limits are not this condition's
    node = check(accepted_estimate(5.0, yield_force_n=0.5))
    assert node.status == Status.SUCCESS
    assert node.feedback_message == "0.89 N per finger carries it; the deformation allows 15.00 N"


def test_fails_without_an_accepted_estimate():
    assert check(None).feedback_message == "no hold force to check: no stiffness estimate on the blackboard"
    refused = check(refused_estimate("poor Hooke's-law fit: R^2 0.40 is below 0.85"))
    assert refused.status == Status.FAILURE
    assert refused.feedback_message == "no hold force to check: poor Hooke's-law fit: R^2 0.40 is below 0.85"


def test_unknown_width_is_a_clear_failure():
    node = check(accepted_estimate(0.5, width_mm=0.0))
    assert node.status == Status.FAILURE
    assert "the object's width is unknown" in node.feedback_message
