"""in_hand_shift beside force_hold on the mock hand with a free 1-D elastic object."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import ParallelPolicy, Status

from behaviours.force_hold import ForceHold
from behaviours.in_hand_shift import InHandShift
from behaviours.sense import Sense
from vfgrasp_bt import keys as K

from .force_world import squeeze_cell

BB = py_trees.blackboard.Blackboard


def make(distance_mm, with_servo=True):
    cell, rig, world = squeeze_cell(k_n_per_mm=0.5)
    c0 = world.contact_closure()
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = c0
    BB.set(K.CONTACT_CLOSURE, dict.fromkeys(rig.hand.fingers, c0))
    shift = InHandShift(name="shift", distance_mm=distance_mm)
    hold = ForceHold(name="hold", target_n=1.0, hand_n_per_closure=1e4)
    hold.k = None
    BB.set(K.STIFFNESS, {"stiffness_n_per_mm": 0.5, "width_mm": 50.0, "mass_g": 20.0, "refused": ""})
    if with_servo:
        stage = py_trees.composites.Parallel("move", policy=ParallelPolicy.SuccessOnSelected([shift]),
                                             children=[hold, shift])
    else:
        stage = shift
    root = py_trees.composites.Sequence("root", memory=False, children=[Sense(name="sense"), stage])
    for node in root.iterate():
        node.setup(cell=cell)
    rig.camera.start()
    return root, stage, shift, hold, rig, world


def run(root, stage, rig, n=200):
    forces = []
    for _ in range(n):
        root.tick_once()
        rig.hand.flush()
        forces.append(dict(BB.get(K.FORCE_N)))
        if stage.status != Status.RUNNING:
            break
    return forces


@pytest.mark.parametrize("distance_mm", [10.0, -10.0])
def test_shift_lands_within_2_mm_with_the_force_kept(distance_mm):
    root, stage, shift, hold, rig, world = make(distance_mm)
    centre0 = world.centre_mm
    forces = run(root, stage, rig)
    settled = next(e.time_s for e in hold.events if e.kind == "force_settled")
    forces = forces[round(settled * 30):]
    assert shift.status == Status.SUCCESS, shift.feedback_message
    assert world.centre_mm - centre0 == pytest.approx(distance_mm, abs=2.0), "ground truth of the 1-D world"
    (ev,) = [e for e in shift.events if e.kind == "shifted"]
    assert ev.values["measured_mm"] == pytest.approx(distance_mm, abs=0.5)
    assert all(abs(f[s] - 1.0) <= 0.2 for f in forces for s in f), "grip force within 20 % of target"
    assert BB.get(K.HAND_SHIFT)["left"] == pytest.approx(-BB.get(K.HAND_SHIFT)["right"])


def test_without_a_force_servo_it_fails_clearly():
    root, stage, shift, _hold, rig, _world = make(10.0, with_servo=False)
    run(root, stage, rig, 5)
    assert shift.status == Status.FAILURE
    assert shift.feedback_message == ("no force servo is running: run in_hand_shift beside force_hold in "
                                      "a parallel")


def test_times_out_when_the_fingers_cannot_follow():
    root, stage, shift, _hold, rig, _world = make(10.0)
    shift.p.timeout_s = 1.5
    while not (BB.exists(K.FORCE_SERVO) and BB.get(K.FORCE_SERVO)["settled"]):
        root.tick_once()
        rig.hand.flush()
    rig.hand.speed_per_s = 0.002  # now the fingers barely move
    run(root, stage, rig)
    assert shift.status == Status.FAILURE
    assert shift.feedback_message.startswith("shift reached +0.")
    assert shift.feedback_message.endswith("of +10.0 mm within 1.5 s")


def test_waits_for_the_grip_force_to_settle():
    root, stage, shift, _hold, rig, _world = make(10.0)
    shift.p.timeout_s = 0.5
    rig.hand.speed_per_s = 0.0001  # the servo cannot reach its force
    run(root, stage, rig)
    assert shift.status == Status.FAILURE
    assert shift.feedback_message == "the grip force did not settle within 0.5 s"
