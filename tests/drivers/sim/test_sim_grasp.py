"""Acceptance through the Hand interface only, checked against ground truth (issue 4)."""

from __future__ import annotations

import pytest

from drivers.sim.catalogue import load_catalogue
from tests.drivers.sim.conftest import close_until_stall, lower_and_feed, move, new_cell, run_frames, squeeze
from vfgrasp_bt.core.lift_paths import lift_path

CATALOGUE = {s.name: s for s in load_catalogue()}


@pytest.mark.parametrize("name", sorted(CATALOGUE))
def test_closing_on_each_object_deforms_soft_and_not_rigid(name):
    spec = CATALOGUE[name]
    cell = new_cell(name)
    try:
        lower_and_feed(cell)
        contact = close_until_stall(cell, current_ma=300.0)
        squeeze(cell, contact, extra=0.1)
        truth = cell.truth.ground_truth()
        assert truth["held"], f"{name}: not held between the fingers: {truth['touching']}"
        assert all(v > 0.5 for v in truth["peak_pad_force_n"].values())
        if spec.soft:
            assert truth["max_strain"] > 0.005, f"{name}: a soft item must deform"
        else:
            assert truth["max_strain"] == 0.0
        assert truth["instability_warnings"] == {}
    finally:
        cell.close()


@pytest.mark.parametrize("name, current_ma", [("cream_puff", 1500.0), ("tofu", 1500.0),
                                              ("strawberry", 2000.0), ("potato_chip", 1000.0)])
def test_squeezing_past_the_limits_marks_damage(name, current_ma):
    cell = new_cell(name)
    try:
        lower_and_feed(cell)
        contact = close_until_stall(cell, current_ma=current_ma)
        squeeze(cell, contact, extra=1.0)
        truth = cell.truth.ground_truth()
        assert truth["damaged"], truth
        limit = CATALOGUE[name].damage.max_pad_force_n
        assert any("pad force" in why and f"over the limit {limit:g} N" in why for why in truth["damage"])
    finally:
        cell.close()


def test_a_gentle_squeeze_does_not_damage():
    cell = new_cell("tofu")
    try:
        lower_and_feed(cell)
        contact = close_until_stall(cell, current_ma=200.0)
        squeeze(cell, contact, extra=0.05)
        truth = cell.truth.ground_truth()
        assert truth["held"] and not truth["damaged"], truth["damage"]
    finally:
        cell.close()


def _fast_lift(current_ma: float, extra: float) -> dict:
    cell = new_cell("egg")
    try:
        lower_and_feed(cell)
        contact = close_until_stall(cell, current_ma=current_ma)
        squeeze(cell, contact, extra=extra, frames=10)
        start = cell.arm.pose()
        for w in lift_path(start, start.offset(dz_mm=100.0), "fast", max_speed_mm_s=500.0,
                           max_accel_mm_s2=20000.0):
            move(cell, w.pose, w.speed_mm_s, w.accel_mm_s2)
        run_frames(cell, 10)
        return cell.truth.ground_truth()
    finally:
        cell.close()


def test_low_friction_item_slips_out_with_a_weak_grip_and_holds_with_a_firm_one():
    weak = _fast_lift(current_ma=150.0, extra=0.1)
    firm = _fast_lift(current_ma=600.0, extra=0.1)
    assert not weak["held"] and weak["height_mm"] < 10.0, weak
    assert firm["held"] and firm["lifted"] and not firm["dropped"], firm
    assert firm["height_mm"] > 90.0 and firm["slip_mm"] < 5.0


def test_a_proximal_blocked_finger_wraps():
    """Block the left proximal joint (an obstacle stopping that link) and close: the distal link
    curls in, the free finger's proximal link leads (r1/k1 >> r2/k2)."""
    cell = new_cell("egg")
    world = cell.truth.world
    mj, m = world.mj, world.model
    j1 = mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, "left_j1")
    m.jnt_range[j1] = (0.0, 0.15)          # the obstacle: the proximal link stops at 0.15 rad
    try:
        cell.hand.set_current_limit_ma(600.0)
        cell.hand.command({"left": 0.7, "right": 0.4})
        run_frames(cell, 30)
        q = {f: [float(world.data.qpos[a]) for a in world.joint_qadr[f]] for f in ("left", "right")}
        assert q["left"][0] < 0.2          # held by the (soft) limit
        assert q["left"][1] > 0.8, f"distal did not wrap: {q['left']}"
        assert q["right"][0] > 2 * q["right"][1], f"free finger: proximal should lead: {q['right']}"
    finally:
        cell.close()
