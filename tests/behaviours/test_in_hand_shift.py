"""in_hand_shift beside force_hold on the mock hand with a free 1-D elastic object."""

from __future__ import annotations

import dataclasses

import py_trees
import pytest
from py_trees.common import ParallelPolicy, Status

from behaviours.force_hold import ForceHold
from behaviours.in_hand_shift import InHandShift
from behaviours.sense import Sense
from tests.behaviours.force_world import accepted_estimate, squeeze_cell
from tests.core.test_in_hand import MM_PER_PX, fake_frame, fake_object
from vfgrasp_bt.core import keys as K

BB = py_trees.blackboard.Blackboard


def make(distance_mm, with_servo=True, config=None, eye=None, **params):
    cell, rig, world = squeeze_cell(k_n_per_mm=0.5)
    if config is not None:
        cell = dataclasses.replace(cell, config=config)
    c0 = world.contact_closure()
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = c0
    BB.set(K.CONTACT_CLOSURE, dict.fromkeys(rig.hand.fingers, c0))
    shift = InHandShift(name="shift", distance_mm=distance_mm, **params)
    hold = ForceHold(name="hold", target_n=1.0, servo_n_per_closure=1e4)
    BB.set(K.STIFFNESS, accepted_estimate(0.5))
    if with_servo:
        stage = py_trees.composites.Parallel("move", policy=ParallelPolicy.SuccessOnSelected([shift]),
                                             children=[hold, shift])
    else:
        stage = shift
    first = [Sense(name="sense")] + ([eye(world)] if eye is not None else [])
    root = py_trees.composites.Sequence("root", memory=False, children=[*first, stage])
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


class Eye(py_trees.behaviour.Behaviour):
    """Writes the camera frame and the object's observation as the 1-D world's object moves."""

    def __init__(self, world, seen=True):
        super().__init__("eye")
        self.world, self.seen = world, seen

    def update(self):
        frame = fake_frame()
        BB.set(K.CAMERA_FRAME, frame)
        BB.set(K.OBJECT_OBS, fake_object(frame.intrinsics.ppx + self.world.centre_mm / MM_PER_PX, self.seen))
        return Status.SUCCESS


class StuckEye(Eye):
    """The object stays where it was in the image whatever the fingers do."""

    def update(self):
        frame = fake_frame()
        BB.set(K.CAMERA_FRAME, frame)
        BB.set(K.OBJECT_OBS, fake_object(frame.intrinsics.ppx))
        return Status.SUCCESS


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


def test_times_out_when_the_fingers_cannot_follow():
    root, stage, shift, _hold, rig, _world = make(10.0)
    shift.p.timeout_s = 1.5
    while not (BB.exists(K.FORCE_SERVO) and BB.get(K.FORCE_SERVO).settled):
        root.tick_once()
        rig.hand.flush()
    rig.hand.speed_per_s = 0.002  # now the fingers barely move
    run(root, stage, rig)
    assert shift.status == Status.FAILURE
    assert shift.feedback_message.startswith("shift reached +0.")
    assert shift.feedback_message.endswith("of +10.0 mm within 1.5 s (closure)")


def test_waits_for_the_grip_force_to_settle():
    root, stage, shift, _hold, rig, _world = make(10.0)
    shift.p.timeout_s = 0.5
    rig.hand.speed_per_s = 0.0001  # the servo cannot reach its force
    run(root, stage, rig)
    assert shift.status == Status.FAILURE
    assert shift.feedback_message == "the grip force did not settle within 0.5 s"


# a shift of +10 mm set up (make's keywords) so that it must fail, the ticks it gets, and what it says
FAILS_CLEARLY = [
    pytest.param({"with_servo": False}, 5,
                 "no force servo is running: run in_hand_shift beside force_hold in a parallel",
                 id="without-a-force-servo"),
    pytest.param({"eye": lambda w: Eye(w, seen=False), "measure": "vision"}, 200,
                 "measure: vision needs the object, both fingers and depth in the image; none at the start",
                 id="vision-required-but-unseen"),
    pytest.param({"eye": StuckEye, "max_travel_mm": 5.0}, 400,
                 "the object did not follow the fingers: commanded +5.0 mm, measured +0.00 mm of +10.0 mm (vision)",
                 id="object-does-not-follow-the-fingers"),
]


@pytest.mark.parametrize(("setup", "ticks", "message"), FAILS_CLEARLY)
def test_fails_clearly(setup, ticks, message):
    root, stage, shift, _hold, rig, _world = make(10.0, **setup)
    run(root, stage, rig, ticks)
    assert shift.status == Status.FAILURE
    assert shift.feedback_message == message


@pytest.mark.parametrize("distance_mm", [10.0, -10.0])
def test_vision_closes_the_loop_when_the_hand_constant_is_wrong(distance_mm):
    # the behaviour believes 150 mm per closure, the world moves 60: the closures alone would stop at 4 mm
    root, stage, shift, _hold, rig, world = make(distance_mm, eye=Eye, travel_mm_per_closure=150.0)
    centre0 = world.centre_mm
    run(root, stage, rig, 400)
    assert shift.status == Status.SUCCESS, shift.feedback_message
    (ev,) = [e for e in shift.events if e.kind == "shifted"]
    assert ev.values["measured_by"] == "vision"
    assert world.centre_mm - centre0 == pytest.approx(distance_mm, abs=0.5 + 1e-9)
    assert ev.values["commanded_mm"] == pytest.approx(2.5 * distance_mm, rel=0.1)


def test_without_an_image_auto_measures_by_the_closures():
    root, stage, shift, _hold, rig, _world = make(10.0)
    run(root, stage, rig)
    (ev,) = [e for e in shift.events if e.kind == "shifted"]
    assert ev.values["measured_by"] == "closure"
    assert ev.values["travel_from"] == "default 60 mm (run `vfgrasp calibrate hand`)"


def test_the_travel_comes_from_the_hand_calibration(tmp_path):
    from vfgrasp_bt.core.calibration import HandCalibration, hand_calibration_to_yaml

    (tmp_path / "calibration").mkdir()
    cal = HandCalibration(25.0, 90.0, 0.1, (0.2, 1.0), travel_mm_per_closure=60.0)
    (tmp_path / "calibration" / "lab.hand.yaml").write_text(hand_calibration_to_yaml(cal))
    root, stage, shift, _hold, rig, world = make(10.0, config={"_path": str(tmp_path / "lab.yaml"), "cell": "lab"})
    centre0 = world.centre_mm
    run(root, stage, rig)
    (ev,) = [e for e in shift.events if e.kind == "shifted"]
    assert (ev.values["travel_from"], ev.values["travel_mm_per_closure"]) == ("hand calibration", 60.0)
    assert world.centre_mm - centre0 == pytest.approx(10.0, abs=0.5 + 1e-9)

