"""force_hold on the mock hand with a 1-D elastic object: settling, holding, limits, refusals."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from tests.behaviours.force_hold_rig import BB, make, tick
from tests.behaviours.force_world import accepted_estimate, refused_estimate
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.grip_watch import GuardEvent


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
    targets, at_ceiling = [], []
    for i in range(4):
        events = tuple(GuardEvent("rotation" if i % 2 else "drop", 0.3 + i, 9.0, 6.0, 0, "lift") for _ in range(i + 1))
        BB.set(K.GUARD_EVENTS, events)
        tick(root, rig, 1)
        targets.append(BB.get(K.FORCE_TARGET)["left"])
        at_ceiling.append(BB.get(K.HOLD_AT_CEILING))
    assert targets == pytest.approx([0.8905 + 0.3, 0.8905 + 0.6, 1.5, 1.5], abs=1e-3)
    assert at_ceiling == [False, False, True, True], "a lift reads when a slip can no longer raise the hold"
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
        BB.clear()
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
