"""force_hold on the mock hand with a 1-D elastic object: settling, holding, limits, refusals."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from behaviours.force_hold import ForceHold
from tests.behaviours.force_world import accepted_estimate, refused_estimate, squeeze_cell
from tests.behaviours.rooted import behind_sense
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.force_servo import ServoState
from vfgrasp_bt.core.perception.grip_watch import GuardEvent
from vfgrasp_bt.core.types import PerFinger

BB = py_trees.blackboard.Blackboard


def make(k=0.5, stiffness_value=None, **params):
    cell, rig, world = squeeze_cell(k_n_per_mm=k)
    c0 = world.contact_closure()
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = c0
    BB.set(K.CONTACT_CLOSURE, dict.fromkeys(rig.hand.fingers, c0))
    if stiffness_value is not None:
        BB.set(K.STIFFNESS, stiffness_value)
    params.setdefault("servo_n_per_closure", 1e4)  # the mock hand itself is rigid
    hold = ForceHold(name="hold", **params)
    root = behind_sense(cell, hold)
    return root, hold, rig, world


def servo_state(time_s, target_n, closure):
    """A force servo's state as `force_hold` leaves it, holding `target_n` at `closure` per finger."""
    fingers = ("left", "right")
    return ServoState(time_s, True, True, target_n, PerFinger(dict.fromkeys(fingers, 0.0)),
                      PerFinger(dict.fromkeys(fingers, closure)), 25.0)


def tick(root, cell_rig, n):
    trace = []
    for _ in range(n):
        root.tick_once()
        cell_rig.hand.flush()
        trace.append((cell_rig.clock.now(), dict(BB.get(K.FORCE_N) or {})))
        if root.children[-1].status != Status.RUNNING:
            break
    return trace


@pytest.mark.parametrize(("k", "allowed_strain"), [(0.1, 0.2), (0.5, 0.06), (5.0, 0.06)])
def test_target_from_stiffness_settles_within_half_a_second_and_holds(k, allowed_strain):
    root, hold, rig, _world = make(k, accepted_estimate(k), allowed_strain=allowed_strain)
    trace = tick(root, rig, 60)
    assert hold.status == Status.RUNNING
    target = BB.get(K.FORCE_TARGET)
    # 1.5 * 0.02 kg * (9.81 + 8) / (2 * 0.3) = 0.89 N; the allowed deformation permits it
    assert target == pytest.approx({"left": 0.8905, "right": 0.8905}, abs=0.01)
    (settled,) = [e for e in hold.events if e.kind == "force_settled"]
    assert settled.values["settle_time_s"] < 0.5
    t_settled = settled.time_s
    after = [f for t, f in trace if t >= t_settled]
    assert all(abs(f[s] - 0.8905) <= 0.1 * 0.8905 for f in after for s in f), "holds within 10 %"
    servo = BB.get(K.FORCE_SERVO)
    assert servo.settled is True and servo.time_s == pytest.approx(rig.clock.now())


def test_holds_through_a_disturbance():
    root, _hold, rig, world = make(0.5, accepted_estimate(0.5))
    tick(root, rig, 20)
    world.width_mm += 1.0  # the object shifts/swells: the force jumps by 0.5 N
    trace = tick(root, rig, 15)
    assert abs(trace[-1][1]["left"] - 0.8905) <= 0.1 * 0.8905


def test_the_servo_lets_go_once_the_place_sets_the_item_down():
    # beside a place that opens the fingers onto the table, the servo's closure would win every tick
    root, hold, rig, _world = make(0.5, accepted_estimate(0.5))
    tick(root, rig, 20)
    held = dict(rig.hand.target)
    BB.set(K.SETTING_DOWN, True)
    opening = {f: c - 0.05 for f, c in held.items()}
    rig.hand.command(opening)  # the place's command this tick, before the servo's
    tick(root, rig, 5)
    assert hold.status == Status.RUNNING and rig.hand.target == pytest.approx(opening)
    assert "sets the item down" in hold.feedback_message


def test_explicit_target_and_duration():
    root, hold, rig, _world = make(0.5, None, target_n=1.0, duration_s=0.6, servo_n_per_closure=60.0)
    tick(root, rig, 30)
    assert hold.status == Status.SUCCESS
    assert BB.get(K.FORCE_N)["left"] == pytest.approx(1.0, rel=0.1)


def test_no_target_fails_clearly():
    root, hold, rig, _world = make(0.5, None)
    tick(root, rig, 1)
    assert hold.status == Status.FAILURE
    assert hold.feedback_message == ("no force target: give target_n or estimate the stiffness first "
                                     "(no stiffness estimate on the blackboard)")


def test_refused_stiffness_gives_no_target():
    root, hold, rig, _world = make(0.5, refused_estimate("poor Hooke's-law fit: R^2 0.40 is below 0.85"))
    tick(root, rig, 1)
    assert hold.status == Status.FAILURE
    assert hold.feedback_message.endswith("(poor Hooke's-law fit: R^2 0.40 is below 0.85)")


def test_infeasible_force_names_the_numbers():
    # 2 kg on a very soft object: carrying needs far more than 6 % deformation allows
    root, hold, rig, _world = make(0.05, accepted_estimate(0.05, mass_g=2000.0))
    tick(root, rig, 1)
    assert hold.status == Status.FAILURE
    assert hold.feedback_message == (
        "no grip force fits: carrying 2000 g at 8 m/s^2 with friction 0.3 needs at least 89.05 N per "
        "finger, but the allowed deformation 3.00 mm at 0.05 N/mm allows at most 0.15 N")


def test_stays_within_the_closure_limit_and_fails_when_the_object_is_lost():
    root, hold, rig, world = make(0.5, accepted_estimate(0.5), max_closure=0.6)
    tick(root, rig, 20)
    world.present = False
    trace = tick(root, rig, 90)
    assert hold.status == Status.FAILURE
    assert "at the closure limit 0.6 with under half the target 0.89 N: object lost" in hold.feedback_message
    assert max(c for _, cmd in rig.hand.commands for c in cmd.values()) <= 0.6 + 1e-9
    assert len(trace) < 90


def test_drop_guard_detection_raises_the_target():
    root, hold, rig, _world = make(0.5, accepted_estimate(0.5))
    tick(root, rig, 10)
    BB.set(K.GUARD_EVENTS, (GuardEvent("drop", 0.3, 9.0, 6.0, 0, "lift"),))
    tick(root, rig, 1)
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(0.8905 * 1.25, abs=0.01)
    assert [e.kind for e in hold.events].count("force_boost") == 1


def test_each_slip_raises_the_target_a_step_up_to_the_deformation_limit():
    # 0.5 N/mm, 6 % of 50 mm: the deformation allows 1.5 N; carrying 20 g needs 0.89 N
    root, hold, rig, _world = make(0.5, accepted_estimate(0.5), slip_boost=0.1, slip_step_n=0.3)
    tick(root, rig, 10)
    targets = []
    for i in range(4):
        events = tuple(GuardEvent("rotation" if i % 2 else "drop", 0.3 + i, 9.0, 6.0, 0, "lift") for _ in range(i + 1))
        BB.set(K.GUARD_EVENTS, events)
        tick(root, rig, 1)
        targets.append(BB.get(K.FORCE_TARGET)["left"])
    assert targets == pytest.approx([0.8905 + 0.3, 0.8905 + 0.6, 1.5, 1.5], abs=1e-3)
    boosts = [e for e in hold.events if e.kind == "force_boost"]
    assert len(boosts) == 3 and boosts[-1].message == "drop detection: target 1.49 -> 1.50 N (at most 1.50 N)"


def test_an_item_pushed_up_into_the_hand_does_not_raise_the_target():
    root, hold, rig, _world = make(0.5, accepted_estimate(0.5), slip_boost=0.5)
    tick(root, rig, 10)
    BB.set(K.GUARD_EVENTS, (GuardEvent("drop", 0.3, -9.0, 6.0, 0, "lift"),))
    tick(root, rig, 1)
    assert BB.get(K.FORCE_TARGET)["left"] == pytest.approx(0.8905, abs=1e-3)
    assert not [e for e in hold.events if e.kind == "force_boost"]


def test_a_grip_force_that_stays_low_once_settled_is_a_slip():
    root, hold, rig, world = make(0.5, accepted_estimate(0.5), slip_boost=0.2, loss_share=0.5, loss_s=0.2)
    tick(root, rig, 20)
    assert hold.servo.settled_s is not None
    world.law = lambda _d: 0.2   # the item slides between the pads: the force no longer follows the closure
    tick(root, rig, 8)           # 0.27 s under half the target
    (boost,) = [e for e in hold.events if e.kind == "force_boost"]
    assert boost.message.startswith("grip force under 0.5 of the target: target 0.89 -> 1.07 N")


def test_the_guard_keeps_the_servo_under_the_recipes_grip_limit():
    root, hold, rig, _world = make(0.5, None, target_n=3.0, servo_n_per_closure=60.0)
    import dataclasses

    from drivers.guard import GuardedHand
    from vfgrasp_bt.core.limits import Limits

    limits = Limits(max_grip_force_n=1.2, max_closure_speed_per_s=100.0)
    cell = dataclasses.replace(hold.cell, hand=GuardedHand(rig.hand, limits, rig.clock,
                                                           hold.cell.force))
    for node in root.iterate():
        node.setup(cell=cell)
    forces = [max(f.values()) for _, f in tick(root, rig, 60)]
    assert hold.status == Status.RUNNING
    assert max(forces[10:]) <= 1.2 + 0.25, max(forces)   # about one slow step (0.24 N here) past the limit
    assert cell.hand.clamps["max_grip_force_n"] > 0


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
        py_trees.blackboard.Blackboard.clear()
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


def _settled(hold):
    (settled,) = [e for e in hold.events if e.kind == "force_settled"]
    return settled


def test_feedforward_steps_the_first_command_by_its_share_of_the_error_over_the_plant_gain():
    root, hold, rig, _world = make(0.5, accepted_estimate(0.5), feedforward=0.8, kp=0.3, ki=8.0)
    tick(root, rig, 1)
    servo = hold.servo
    g = servo.plant_n_per_closure
    e = hold.target_n            # nothing is pressed at the contact closure; the first tick integrates no time
    for f in rig.hand.fingers:
        assert servo.command[f] - servo.base[f] == pytest.approx((0.3 * e + 0.8 * e) / g, rel=1e-6)
    tick(root, rig, 59)
    # the pre-load is taken once: afterwards it is an ordinary PI (the integral carries the step)
    assert servo.preload is False


def test_feedforward_settles_a_large_step_sooner_than_the_pi_alone():
    times = {}
    for ff in (0.0, 0.8):
        py_trees.blackboard.Blackboard.clear()
        root, hold, rig, _world = make(0.1, accepted_estimate(0.1), allowed_strain=0.2, feedforward=ff)
        trace = tick(root, rig, 60)
        settled = _settled(hold)
        times[ff] = settled.values["settle_time_s"]
        target = hold.target_n
        t_settled = settled.time_s
        after = [f for t, f in trace if t >= t_settled]
        assert all(abs(f[s] - target) <= 0.1 * target for f in after for s in f), f"feedforward {ff}: holds"
    assert times[0.8] < times[0.0], times


def test_no_feedforward_on_a_hard_items_lower_bound():
    # the probe saw at least 1 N/mm: the plant gain is unknown above that, so no step is sized on it
    bound = accepted_estimate(1.0, klass="hard", bound=True)
    root, hold, rig, _world = make(20.0, bound, target_n=3.0, feedforward=0.8, kp=0.3)
    tick(root, rig, 1)
    for f in rig.hand.fingers:
        assert hold.servo.command[f] - hold.servo.base[f] == pytest.approx(0.3 * 3.0 / hold.servo.plant_n_per_closure,
                                                                        rel=1e-6)
