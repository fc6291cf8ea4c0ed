"""soft_limit: a refused probe's secant stiffness ends the attempt on an item too soft to carry."""

from __future__ import annotations

import py_trees
from py_trees.common import Status

from behaviours.soft_limit import SoftLimit
from tests.behaviours.force_world import accepted_estimate, refused_estimate, squeeze_cell
from vfgrasp_bt.core import keys as K

BB = py_trees.blackboard.Blackboard
POOR_FIT = "poor Hooke's-law fit: R^2 0.70 is below 0.85"


def check(value, **params):
    cell, _rig, _world = squeeze_cell(k_n_per_mm=0.5)
    if value is not None:
        BB.set(K.STIFFNESS, value)
    node = SoftLimit(name="soft", allowed_strain=0.15, accel_m_s2=5.0, **params)
    node.setup(cell=cell)
    node.tick_once()
    return node


def test_a_gel_the_probe_pressed_to_its_strain_limit_with_a_fraction_of_the_carry_force_is_refused():
    # 3 mm at 0.3 N: 0.1 N/mm; carrying 40 g needs 1.48 N, ~14.8 mm, over 15 % of 50 mm
    gel = refused_estimate(POOR_FIT, mass_g=40.0, curve=((0.0, 0.2, 0), (1.5, 0.25, 1), (3.0, 0.3, 1)))
    node = check(gel)
    assert node.status == Status.FAILURE
    assert node.feedback_message == (
        "too soft to carry: the probe compressed it 3.0 mm at 0.30 N; carrying ~40 g needs 1.48 N per finger, "
        "which would compress it ~14.8 mm, over the allowed 7.5 mm")
    assert BB.get(K.GRIP_EXHAUSTED) == node.feedback_message, "regrasp will not press it again"


def test_a_firmer_refused_item_goes_on_to_the_squeeze():
    # 1 mm at 0.9 N: carrying 40 g compresses it ~1.6 mm
    firm = refused_estimate(POOR_FIT, mass_g=40.0, curve=((0.0, 0.3, 0), (0.5, 0.6, 1), (1.0, 0.9, 1)))
    node = check(firm)
    assert node.status == Status.SUCCESS
    assert node.feedback_message == "the refused probe does not say it is too soft to carry"
    assert not BB.exists(K.GRIP_EXHAUSTED)


def test_travel_the_image_shows_was_not_compression_does_not_count():
    # the fingers travelled 5 mm at 0.5 N, but the pads' gap closed 0.5 mm: the item slid, it is firm
    slid = refused_estimate(POOR_FIT, mass_g=40.0, curve=((0.0, 0.2, 0), (2.5, 0.4, 1), (5.0, 0.5, 1)),
                            gap_closed_mm=0.5)
    assert check(slid).status == Status.SUCCESS
    squashed = refused_estimate(POOR_FIT, mass_g=40.0, curve=((0.0, 0.2, 0), (2.5, 0.4, 1), (5.0, 0.5, 1)),
                                gap_closed_mm=4.5)
    assert check(squashed).status == Status.FAILURE


def test_a_probe_that_barely_deformed_the_item_or_an_accepted_one_says_nothing():
    rigid = refused_estimate(POOR_FIT, mass_g=400.0, curve=((0.0, 0.3, 0), (0.1, 0.9, 1)))
    assert check(rigid).status == Status.SUCCESS
    assert check(accepted_estimate(0.01, mass_g=400.0)).status == Status.SUCCESS
    assert check(None).feedback_message == "no refused probe to judge"
