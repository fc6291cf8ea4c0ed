"""force_hold without a usable estimate or a feasible force: the fallbacks (present, carry), the
infeasible choices, blind fingers, an item seen moving in the probe, and taking over from the probe."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from tests.behaviours.force_hold_rig import BB, make, servo_state, tick
from tests.behaviours.force_world import accepted_estimate, refused_estimate
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.types import PerFinger


def test_fallback_holds_the_present_force_without_an_estimate():
    root, hold, rig, world = make(0.5, refused_estimate("poor fit"), fallback="present")
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = world.contact_closure() + 0.02  # 2.4 mm: 1.2 N
    BB.set(K.FORCE_N, PerFinger(world.read()))
    tick(root, rig, 20)
    assert hold.status == Status.RUNNING
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(1.2, abs=0.01)


def test_fallback_present_continues_the_target_of_a_servo_that_just_ran():
    # the pre-lift hold held 0.7 N; the measured force now reads 1.2 N (it fluctuates under load):
    # the servo beside the lift keeps 0.7 N instead of re-reading the force
    root, hold, rig, world = make(0.5, refused_estimate("poor fit"), fallback="present")
    closure = world.contact_closure() + 0.02
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = closure
    BB.set(K.FORCE_N, PerFinger(world.read()))
    BB.set(K.FORCE_SERVO, servo_state(rig.clock.now(), 0.7, closure))
    tick(root, rig, 20)
    assert hold.status == Status.RUNNING
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(0.7)
    (chosen,) = [e for e in hold.events if e.kind == "force_target"]
    assert "held just before" in chosen.message


def test_fallback_present_rereads_the_force_when_the_last_servo_is_stale():
    root, _hold, rig, world = make(0.5, refused_estimate("poor fit"), fallback="present",
                                  handoff_s=0.2)
    closure = world.contact_closure() + 0.02
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = closure
    BB.set(K.FORCE_N, PerFinger(world.read()))
    BB.set(K.FORCE_SERVO, servo_state(rig.clock.now() - 5.0, 0.7, closure))
    tick(root, rig, 20)
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(1.2, abs=0.01)


def _left_reads_nothing(world):
    """The left finger presses the item off its sensing pad: its sensor reads 0."""
    read = world.read
    world.read = lambda: {**read(), "left": 0.0}


def test_grip_force_each_lets_a_blind_finger_run_on():
    root, _hold, rig, world = make(0.5, accepted_estimate(0.5), allowed_strain=0.06)
    _left_reads_nothing(world)
    tick(root, rig, 60)
    # the left finger closes on, pushing the item; the right one backs off to keep its force
    assert rig.hand.closure["left"] - rig.hand.closure["right"] > 0.1


def test_grip_force_max_holds_with_one_blind_finger():
    root, hold, rig, world = make(0.5, accepted_estimate(0.5), allowed_strain=0.06, grip_force="max")
    _left_reads_nothing(world)
    tick(root, rig, 60)
    assert hold.status == Status.RUNNING
    # the item between the fingers feels the right pad's force on both sides
    assert world.k_n_per_mm * world.compression_mm() == pytest.approx(0.8905, rel=0.1)
    assert abs(rig.hand.closure["left"] - rig.hand.closure["right"]) < 0.02


def _refused_with_curve(peak_n, mass_g=98.0):
    # a refused probe that pressed the item up to peak_n (rows: deformation mm, force N, fitted)
    return refused_estimate("poor fit", mass_g=mass_g,
                            curve=((0.0, 0.05, 1), (0.5, 0.5 * peak_n, 1), (1.0, peak_n, 1), (1.2, 0.9 * peak_n, 1)))


def test_fallback_carry_never_exceeds_what_a_refused_probe_pressed():
    # no grip now (under min_force_n) and a size-based mass of 98 g: carrying it would ask 3.6 N, more
    # than the 0.95 N the probe pressed the item with; the servo holds the probed force instead
    root, hold, rig, _world = make(0.5, _refused_with_curve(0.95), fallback="present", accel_m_s2=5.0)
    tick(root, rig, 1)
    assert hold.status == Status.RUNNING
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(0.95)
    (chosen,) = [e for e in hold.events if e.kind == "force_target"]
    assert "capped at the 0.95 N the probe pressed it with" in chosen.message
    assert chosen.values["carry_min_n"] == pytest.approx(3.636, abs=0.01)


def test_fallback_carry_below_the_probed_force_is_kept():
    root, _hold, rig, _world = make(0.5, _refused_with_curve(5.0, mass_g=20.0), fallback="carry")
    tick(root, rig, 1)
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(0.8905, abs=0.01)


def guarded(root, rig):
    """Put the runner's limit guard between the behaviours and the mock hand (it remembers the
    last command, as on a real run) and set the tree up on that cell."""
    import dataclasses

    from drivers.guard import GuardedHand
    from vfgrasp_bt.core.limits import Limits

    hold = root.children[-1]
    cell = dataclasses.replace(hold.cell, hand=GuardedHand(rig.hand, Limits(max_closure_speed_per_s=100.0), rig.clock))
    for node in root.iterate():
        node.setup(cell=cell)
    return cell


def test_takes_over_from_the_last_command_not_the_lagging_closure():
    # The probe told the fingers to close 0.05 past contact; loaded, they sit at 0.02 past it (1.2 N).
    # Starting from the present closure would loosen the grip; the servo continues from the command.
    root, _hold, rig, world = make(0.5, None, target_n=1.2)
    cell = guarded(root, rig)
    c0 = world.contact_closure()
    cell.hand.command(dict.fromkeys(rig.hand.fingers, c0 + 0.05))
    for f in rig.hand.fingers:
        rig.hand.closure[f] = c0 + 0.02
    root.tick_once()
    servo = BB.get(K.FORCE_SERVO)
    assert servo.closure == pytest.approx(dict.fromkeys(rig.hand.fingers, c0 + 0.05), abs=1e-3)


def test_without_a_remembered_command_it_starts_from_the_present_closure():
    root, _hold, rig, world = make(0.5, None, target_n=1.2)
    c0 = world.contact_closure()
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = c0 + 0.02
    root.tick_once()
    assert BB.get(K.FORCE_SERVO).closure == pytest.approx(dict.fromkeys(rig.hand.fingers, c0 + 0.02), abs=1e-3)


def _grip_at(rig, world, compression_closure):
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = world.contact_closure() + compression_closure
    BB.set(K.FORCE_N, PerFinger(world.read()))


def test_fallback_present_raises_a_weak_grip_towards_the_carry_force_up_to_the_probed_force():
    # a squeeze that stopped early left 0.6 N on a ~55 g item (carrying it needs 2.0 N); the refused
    # probe pressed it with 1.1 N: the servo holds 1.1 N, what the item is known to take
    root, hold, rig, world = make(0.5, _refused_with_curve(1.1, mass_g=55.0), fallback="present", accel_m_s2=5.0)
    _grip_at(rig, world, 0.01)  # 1.2 mm: 0.6 N
    tick(root, rig, 1)
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(1.1)
    (chosen,) = [e for e in hold.events if e.kind == "force_target"]
    assert "raised to 1.10 N" in chosen.message and chosen.values["present_n"] == pytest.approx(0.6)


def test_fallback_present_keeps_a_grip_that_already_carries():
    root, _hold, rig, world = make(0.5, _refused_with_curve(3.0, mass_g=20.0), fallback="present", accel_m_s2=5.0)
    _grip_at(rig, world, 0.02)  # 1.2 N, more than the 0.74 N that carries 20 g
    tick(root, rig, 1)
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(1.2, abs=0.01)


def test_an_item_seen_moving_in_the_probe_is_held_below_that_force():
    # the carry force (0.89 N for 20 g) is more than the 0.5 N at which the probe saw the item move
    value = accepted_estimate(5.0, yield_force_n=0.5)
    root, hold, rig, _world = make(5.0, value, infeasible="spare")
    tick(root, rig, 40)
    assert hold.status == Status.RUNNING
    assert BB.get(K.FORCE_TARGET) == pytest.approx({"left": 0.4, "right": 0.4})   # 0.8 of 0.5 N
    (event,) = [e for e in hold.events if e.kind == "force_infeasible"]
    assert event.message == ("no grip force fits: carrying 20 g at 8 m/s^2 with friction 0.3 needs at least 0.89 N "
                             "per finger, but the probe saw the item move in the grip at 0.50 N: it is held at most "
                             "0.40 N (0.8 of that); holding at 0.40 N")


def test_an_item_seen_moving_fails_the_hold_when_the_product_may_not_be_spared():
    value = accepted_estimate(5.0, yield_force_n=0.5)
    root, hold, rig, _world = make(5.0, value)
    tick(root, rig, 1)
    assert hold.status == Status.FAILURE
    assert hold.feedback_message.endswith("but the probe saw the item move in the grip at 0.50 N: it is held at "
                                          "most 0.40 N (0.8 of that)")


def test_a_refused_probes_slope_sets_the_servo_gain_not_the_target():
    curve = ((0.0, 0.3, 0), (0.0, 0.1, 1), (1.0, 0.6, 1), (2.0, 1.1, 1), (3.0, 1.6, 1))   # 0.5 N/mm
    refused = refused_estimate("poor Hooke's-law fit", curve=curve)
    root, hold, rig, _world = make(0.5, refused, fallback="carry", servo_n_per_closure=100.0,
                                   travel_mm_per_closure=60.0)
    tick(root, rig, 1)
    # the item (2 * 0.5 N/mm * 60 mm per closure = 60 N per closure) in series with the hand (100)
    assert hold.servo.plant_n_per_closure == pytest.approx(1.0 / (1.0 / 60.0 + 1.0 / 100.0))


def test_infeasible_present_holds_what_the_squeeze_reached():
    # 200 g on a soft item: carrying asks 8.9 N, 6 % of 50 mm at 0.5 N/mm allows 1.5 N. A visual squeeze
    # (after hold_feasible failed) left 1.2 N: the servo keeps it, not the 1.5 N deformation limit
    root, hold, rig, world = make(0.5, accepted_estimate(0.5, mass_g=200.0), infeasible="present")
    _grip_at(rig, world, 0.02)  # 2.4 mm: 1.2 N
    tick(root, rig, 1)
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(1.2, abs=0.01)
    (chosen,) = [e for e in hold.events if e.kind == "force_target"]
    assert chosen.message.startswith("1.20 N per finger: the present grip, capped at 1.50 N (no grip force fits: "
                                     "carrying 200 g")
    assert hold.target_max_n == pytest.approx(1.5)  # a guard detection may raise it up to the limit


def test_infeasible_present_never_holds_past_the_deformation_limit():
    root, _hold, rig, world = make(0.5, accepted_estimate(0.5, mass_g=200.0), infeasible="present")
    _grip_at(rig, world, 0.04)  # 4.8 mm: 2.4 N, more than the 1.5 N the deformation allows
    tick(root, rig, 1)
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(1.5)


def test_infeasible_present_keeps_a_grip_a_squeeze_decided_past_the_predicted_limit():
    # the limit is F / k from the probe's k; a squeeze that ended on its grasp index saw the real
    # deformation: its grip stands (a stale, undecided squeeze record does not count)
    for decision, expected in (({"index": "ifg4", "value": 0.151, "closure": {}}, 2.4), (None, 1.5)):
        BB.clear()
        root, hold, rig, world = make(0.5, accepted_estimate(0.5, mass_g=200.0), infeasible="present")
        BB.set(K.GRASP_DECISION, decision)
        _grip_at(rig, world, 0.04)  # 2.4 N
        tick(root, rig, 1)
        assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(expected, abs=0.01), decision
        assert hold.target_max_n == pytest.approx(max(expected, 1.5), abs=0.01)


def test_infeasible_present_without_a_grip_holds_at_the_deformation_limit():
    root, hold, rig, _world = make(0.5, accepted_estimate(0.5, mass_g=200.0), infeasible="present")
    tick(root, rig, 1)  # contact only: no force yet
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(1.5)
    (event,) = [e for e in hold.events if e.kind == "force_infeasible"]
    assert event.message.endswith("no grip to hold: holding at 1.50 N")
