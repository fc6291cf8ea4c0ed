"""drivers.mock: the lockstep clock, hand and arm dynamics, scripted faults and frame sources."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.mock import (
    Fault,
    ManualClock,
    MockArm,
    MockCamera,
    MockFeeder,
    MockForce,
    MockHand,
    cell_from_rig,
    d405_intrinsics,
    make_rig,
)
from vfgrasp_bt.core.errors import DeviceError, DeviceFault, DeviceTimeout
from vfgrasp_bt.core.types import ArmMode, Frame, Pose

DT = 1.0 / 30.0


def frame(i: int, t: float = 0.0, w: int = 424, h: int = 240) -> Frame:
    return Frame(np.zeros((h, w, 3), np.uint8), np.zeros((h, w), np.uint16), 1e-4, d405_intrinsics(w, h), t, i)


def test_manual_clock():
    c = ManualClock(2.0)
    assert c.now() == 2.0
    c.advance(0.5)
    assert c.now() == 2.5


def test_lockstep_clock_moves_one_frame_period_per_read():
    rig = make_rig(fps=20.0)
    rig.camera.start()
    assert rig.clock.now() == 0.0
    f0 = rig.camera.read(1.0)
    f1 = rig.camera.read(1.0)
    assert rig.clock.now() == pytest.approx(0.1)
    assert (f0.index, f1.index) == (0, 1)
    assert f0.timestamp_s == pytest.approx(0.05) and f1.timestamp_s == pytest.approx(0.1)
    assert rig.camera.reads == 2
    assert rig.clock.now() == pytest.approx(0.1)  # nothing else moves time


def test_reads_step_the_hand_and_arm():
    rig = make_rig()
    rig.camera.start()
    rig.hand.command({"left": 1.0, "right": 1.0})
    rig.hand.flush()
    rig.arm.move_to(rig.arm.pose().offset(dz_mm=10.0), 30.0)
    rig.camera.read(1.0)
    assert rig.hand.closure["left"] > 0.0
    assert rig.arm.pose().z_mm == pytest.approx(121.0)


def test_blank_frames_and_intrinsics():
    rig = make_rig(width=64, height=48)
    rig.camera.start()
    f = rig.camera.read(1.0)
    assert f.color_bgr.shape == (48, 64, 3) and f.color_bgr.dtype == np.uint8
    assert f.depth.shape == (48, 64) and f.depth.dtype == np.uint16
    assert f.depth_m()[0, 0] == pytest.approx(0.25)
    assert f.intrinsics == rig.camera.intrinsics == d405_intrinsics(64, 48)


def test_d405_intrinsics_scale_with_resolution():
    full, half = d405_intrinsics(848, 480), d405_intrinsics(424, 240)
    assert full.fx == pytest.approx(426.6) and half.fx == pytest.approx(213.3)
    hfov = 2 * math.degrees(math.atan(full.width / 2 / full.fx))
    assert 85.0 < hfov < 90.0
    assert (half.ppx, half.ppy) == (211.5, 119.5)


def test_read_before_start():
    cam = MockCamera(ManualClock())
    with pytest.raises(DeviceError, match=r"camera: read\(\) before start\(\)"):
        cam.read(1.0)


def test_list_source_then_exhausted():
    cam = MockCamera(ManualClock(), [frame(10), frame(11)])
    cam.start()
    assert [cam.read(1.0).index for _ in range(2)] == [10, 11]
    with pytest.raises(DeviceTimeout) as e:
        cam.read(1.0)
    assert str(e.value) == "camera: the frame source is exhausted"


def test_iterator_source():
    cam = MockCamera(ManualClock(), (frame(i) for i in range(100)))
    cam.start()
    assert [cam.read(1.0).index for _ in range(3)] == [0, 1, 2]


def test_callable_source_gets_index_and_time():
    calls: list[tuple[int, float]] = []

    def source(i: int, t: float) -> Frame:
        calls.append((i, t))
        return frame(i, t, 32, 24)

    cam = MockCamera(ManualClock(), source, fps=10.0)
    cam.start()
    cam.read(1.0)
    f = cam.read(1.0)
    assert calls == [(0, pytest.approx(0.1)), (1, pytest.approx(0.2))]
    assert f.timestamp_s == pytest.approx(0.2)
    assert cam.intrinsics == d405_intrinsics(32, 24)  # follows the frames


def test_camera_timeout_at_s():
    clock = ManualClock()
    cam = MockCamera(clock, fps=10.0, timeout_at_s=0.25)
    cam.start()
    cam.read(1.0)
    cam.read(1.0)
    with pytest.raises(DeviceTimeout) as e:
        cam.read(0.5)  # the frame would land at 0.3 >= 0.25
    assert str(e.value) == "camera: no frame within 0.5 s"
    assert clock.now() == pytest.approx(0.7)  # the wait took the timeout
    with pytest.raises(DeviceTimeout):
        cam.read(0.5)


def test_hand_first_order_dynamics():
    clock = ManualClock()
    hand = MockHand(clock, speed_per_s=100.0, time_constant_s=0.1)
    hand.command({"left": 0.5, "right": 0.5})
    assert hand.target == {"left": 0.0, "right": 0.0}  # nothing moves before flush
    hand.flush()
    assert hand.commands == [(0.0, {"left": 0.5, "right": 0.5})]
    hand.step(0.01)
    assert hand.closure["left"] == pytest.approx(0.05)  # rate = error / tau
    for _ in range(99):
        hand.step(0.01)
    expected = 0.5 * (1 - 0.9**100)  # discrete first-order lag
    assert hand.closure["left"] == pytest.approx(expected, rel=1e-9)
    assert hand.closure["right"] == hand.closure["left"]


def test_hand_speed_limit():
    hand = MockHand(ManualClock(), speed_per_s=1.0, time_constant_s=0.05)
    hand.command({"left": 1.0})
    hand.flush()
    hand.step(0.1)
    assert hand.closure == {"left": pytest.approx(0.1), "right": 0.0}
    assert hand.target == {"left": 1.0, "right": 0.0}  # the other finger keeps its target


def test_hand_command_merges_pending_and_rejects_unknown_fingers():
    hand = MockHand(ManualClock())
    hand.command({"left": 0.2})
    hand.command({"right": 0.4})
    hand.flush()
    assert hand.commands[-1][1] == {"left": 0.2, "right": 0.4}
    hand.flush()
    assert len(hand.commands) == 1  # nothing pending: nothing sent
    with pytest.raises(ValueError, match=r"unknown finger\(s\) \['thumb'\]"):
        hand.command({"thumb": 0.1})


def test_hand_block_at_and_current():
    clock = ManualClock()
    hand = MockHand(clock, stiffness_ma_per_closure=2000.0, current_limit_ma=600.0)
    hand.block_at["left"] = 0.3
    hand.command({"left": 0.4, "right": 0.4})
    hand.flush()
    for _ in range(200):
        hand.step(DT)
    assert hand.closure["left"] == pytest.approx(0.3)
    assert hand.closure["right"] == pytest.approx(0.4, abs=1e-6)
    assert hand.current_ma("left") == pytest.approx(30.0 + 2000.0 * 0.1)
    assert hand.current_ma("right") == 30.0
    s = hand.state()
    assert s.fingers["left"].moving is False  # blocked: not moving though short of the target
    assert s.fingers["right"].moving is False
    hand.command({"left": 1.0})
    hand.flush()
    assert hand.current_ma("left") == 600.0  # capped at the current limit
    hand.set_current_limit_ma(150.0)
    assert hand.current_ma("left") == 150.0
    assert hand.current_limits == [(0.0, 150.0)]


def test_hand_moving_flag_and_state_time():
    clock = ManualClock(1.5)
    hand = MockHand(clock)
    hand.command({"left": 0.8, "right": 0.8})
    hand.flush()
    hand.step(DT)
    s = hand.state()
    assert s.fingers["left"].moving and s.timestamp_s == 1.5
    assert 0.0 < s.closure("left") < 0.8


def test_hand_hold_open_relax():
    hand = MockHand(ManualClock())
    hand.command({"left": 0.6, "right": 0.6})
    hand.flush()
    for _ in range(10):
        hand.step(DT)
    at = dict(hand.closure)
    hand.hold()
    hand.flush()
    assert hand.mode == "hold" and hand.target == at
    for _ in range(10):
        hand.step(DT)
    assert hand.closure == pytest.approx(at)
    hand.relax()
    assert not hand.torque and hand.mode == "relaxed"
    hand.step(DT)
    assert hand.closure == pytest.approx(at)  # torque off: nothing moves
    assert hand.current_ma("left") == 0.0
    hand.open()
    hand.flush()
    assert hand.torque and hand.mode == "open" and hand.target == {"left": 0.0, "right": 0.0}


def test_arm_straight_line_motion_at_speed():
    clock = ManualClock()
    arm = MockArm(clock, home=Pose(0.0, 0.0, 100.0))
    target = Pose(30.0, 40.0, 100.0)
    m = arm.move_to(target, 50.0)
    assert arm.moves == [(0.0, target, 50.0)]
    assert arm.state().mode is ArmMode.MOVING and not m.done()
    arm.step(0.5)  # 25 mm along the 50 mm line
    p = arm.pose()
    assert (p.x_mm, p.y_mm, p.z_mm) == (pytest.approx(15.0), pytest.approx(20.0), pytest.approx(100.0))
    arm.step(0.5)
    assert m.done() and m.error is None and arm.pose() == target
    assert arm.state().mode is ArmMode.IDLE and arm.stopped


def test_arm_rotation_rate():
    arm = MockArm(ManualClock(), home=Pose(0.0, 0.0, 0.0, 0.0))
    m = arm.move_to(Pose(0.0, 0.0, 0.0, -45.0), 100.0)
    arm.step(0.25)
    assert arm.pose().r_deg == pytest.approx(-22.5)  # 90 deg/s
    arm.step(0.25)
    assert m.done() and arm.pose().r_deg == -45.0


def test_arm_stop_and_cancel():
    clock = ManualClock()
    arm = MockArm(clock, home=Pose(0.0, 0.0, 0.0))
    m = arm.move_to(Pose(100.0, 0.0, 0.0), 10.0)
    arm.step(1.0)
    arm.stop()
    assert arm.stops == 1 and arm.stopped
    assert m.done() and m.cancelled and m.error == "cancelled"
    at = arm.pose()
    arm.step(1.0)
    assert arm.pose() == at
    m2 = arm.move_to(Pose(0.0, 0.0, 0.0), 10.0)
    m2.cancel()
    assert arm.motion is None and m2.error == "cancelled"
    m3 = arm.move_to(Pose(0.0, 0.0, 50.0), 10.0)
    m4 = arm.move_to(Pose(0.0, 0.0, 60.0), 10.0)  # a new move replaces the running one
    assert m3.cancelled and arm.motion is m4
    arm.step(100.0)
    m4.cancel()  # a finished motion cannot be cancelled
    assert m4.error is None and not m4.cancelled


def test_faults_fire_by_time():
    clock = ManualClock()
    hand, arm = MockHand(clock), MockArm(clock)
    hand.fault = Fault(0.5, DeviceFault("hand", "overload on left"))
    arm.fault = Fault(1.0, DeviceFault("arm", "collision detected"))
    hand.state()
    hand.command({"left": 0.1})
    arm.state()
    clock.advance(0.5)
    with pytest.raises(DeviceFault, match="hand: overload on left"):
        hand.state()
    with pytest.raises(DeviceFault):
        hand.command({"left": 0.2})
    assert hand.fault.fired
    arm.move_to(Pose(0, 0, 0), 10.0)
    assert not arm.fault.fired
    clock.advance(0.5)
    with pytest.raises(DeviceFault, match="arm: collision detected"):
        arm.state()
    assert arm.error == "arm: collision detected"
    with pytest.raises(DeviceFault):
        arm.move_to(Pose(0, 0, 0), 10.0)
    arm.stop()  # stopping still works on a faulted arm


def test_force_is_a_spring_past_the_block_point():
    hand = MockHand(ManualClock())
    force = MockForce(hand, k_n_per_closure=40.0)
    assert force.read() == {"left": 0.0, "right": 0.0}
    hand.block_at["left"] = 0.3
    hand.command({"left": 0.5, "right": 0.5})
    hand.flush()
    assert force.read() == {"left": pytest.approx(8.0), "right": 0.0}
    hand.command({"left": 0.1})
    hand.flush()
    assert force.read()["left"] == 0.0


def test_feeder_and_truth():
    events: list[str] = []
    feeder = MockFeeder(on_request=lambda: events.append("req"), on_remove=lambda: events.append("rm"))
    feeder.request_object()
    assert feeder.present and feeder.requests == 1
    feeder.remove_object()
    assert not feeder.present and feeder.removals == 1 and events == ["req", "rm"]
    rig = make_rig()
    truth = cell_from_rig(rig).truth.ground_truth()
    assert truth == {"hand_closure": {"left": 0.0, "right": 0.0}, "arm_pose": (250.0, 0.0, 120.0, 0.0),
                     "object_present": False}
