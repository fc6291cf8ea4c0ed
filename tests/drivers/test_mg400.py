"""The MG400 driver over plain sockets against the loopback TCP emulator (feedback every 8 ms)."""

from __future__ import annotations

import pytest

from drivers.mg400 import MG400Arm
from drivers.testing import conformance
from drivers.testing.mg400_emulator import MG400Emulator
from drivers.testing.settings import arm_settings
from vfgrasp_bt.core.errors import ConnectionLost, DeviceFault
from vfgrasp_bt.core.types import ArmMode, Pose


def advance(mg400_arm: MG400Arm):
    return lambda: mg400_arm.wait_for_feedback(1, timeout_s=2.0)


def wait_done(mg400_arm: MG400Arm, motion, packets: int = 1000) -> None:
    for _ in range(packets):
        if motion.done():
            return
        assert mg400_arm.wait_for_feedback(1, timeout_s=2.0)
    raise AssertionError("motion not done")


def test_connect_enables_and_sets_the_speed_factor(mg400_emulator, mg400_arm):
    assert mg400_emulator.enabled and mg400_emulator.speed_factor == 100
    assert mg400_emulator.log[:3] == ["RobotMode()", "EnableRobot()", "SpeedFactor(100)"]
    assert mg400_arm.state().mode == ArmMode.IDLE


def test_passes_conformance(mg400_emulator, mg400_arm):
    conformance.check_arm(mg400_arm, advance(mg400_arm))


def test_movl_is_formatted_like_the_vendor_client_and_arrives(mg400_emulator, mg400_arm):
    m = mg400_arm.move_to(Pose(310, 5, 90, 10), speed_mm_s=250.0, accel_mm_s2=1000.0)
    assert mg400_emulator.log[-1] == "MovL(310.000000,5.000000,90.000000,10.000000,SpeedL=50,AccL=50)"
    wait_done(mg400_arm, m)
    assert m.error is None and mg400_arm.pose().distance_mm(Pose(310, 5, 90, 10)) < 0.5


def test_every_reply_error_id_is_checked(mg400_emulator, mg400_arm):
    mg400_emulator.refuse("MovL", -40001)
    with pytest.raises(DeviceFault) as e:
        mg400_arm.move_to(Pose(300, 0, 80), 50)
    assert str(e.value) == ("arm (MG400 127.0.0.1): MovL(300.000000,0.000000,80.000000,0.000000,SpeedL=10) "
                            "refused: ErrorID -40001 (parameter 1 is out of range)")
    with pytest.raises(DeviceFault, match=r"SpeedFactor\(0\) refused: ErrorID -40001"):
        mg400_arm.set_speed_factor(0)


def test_a_corrupt_feedback_packet_is_counted_and_skipped(mg400_emulator, mg400_arm):
    mg400_emulator.corrupt_feedback(2)
    assert mg400_arm.wait_for_feedback(3, timeout_s=2.0)
    assert mg400_arm.bad_packets == 2 and mg400_arm.state().mode == ArmMode.IDLE


def test_older_firmware_six_value_pose_is_accepted():
    with MG400Emulator(pose_values=6) as emu:
        a = MG400Arm(arm_settings(emu))
        assert a.probe().pose == Pose(300, 0, 100, 0)


def _assert_safe(dynamixel_bus, mg400_emulator, safe_lsb: int = int(150 // 2.69)):
    assert mg400_emulator.queue == [] and mg400_emulator.mode != 7 and "ResetRobot()" in mg400_emulator.log
    for s in dynamixel_bus.servos.values():
        assert dynamixel_bus.wait_until(lambda s=s: s.goal_current == safe_lsb and s.goal_position == s.position)


def test_error_mode_is_a_device_error_with_error_ids_then_safe_state(dynamixel_bus, mg400_emulator, lab_cell):
    arm = lab_cell.arm
    m = arm.move_to(arm.pose().offset(dz_mm=30), 20)
    mg400_emulator.inject_error([22, 37])
    assert arm.wait_for_feedback(2)
    with pytest.raises(DeviceFault) as e:
        arm.state()
    assert str(e.value) == ("arm (MG400 127.0.0.1): robot in error mode (9): GetErrorID codes [22, 37] "
                            "(raw [[22,37],[],[],[],[]]); fix the cause, then ClearError")
    assert m.done() and m.error.startswith("robot in error mode during the move: GetErrorID codes [22, 37]")
    assert lab_cell.make_safe() == []
    _assert_safe(dynamixel_bus, mg400_emulator)
    arm.clear_error()
    assert arm.wait_for_feedback(2) and arm.state().mode == ArmMode.IDLE


def test_a_dropped_connection_is_reported_once_then_safe_state_reconnects(dynamixel_bus, mg400_emulator, lab_cell):
    arm = lab_cell.arm
    m = arm.move_to(arm.pose().offset(dz_mm=40), 20)
    assert arm.wait_for_feedback(2)
    mg400_emulator.drop_connections()
    with arm._cv:
        assert arm._cv.wait_for(lambda: arm._lost is not None, timeout=2.0)
    with pytest.raises(ConnectionLost) as e:
        arm.state()
    assert str(e.value).startswith("arm (MG400 127.0.0.1): feedback connection (port "
                                   f"{mg400_emulator.ports['feedback']}) dropped")
    assert lab_cell.make_safe() == []
    _assert_safe(dynamixel_bus, mg400_emulator)
    assert m.done() and m.error == "stopped before arrival"
    assert arm.wait_for_feedback(2) and arm.state().mode == ArmMode.IDLE  # the link is back
    assert arm.reconnects >= 2


def test_a_motion_command_is_not_resent_after_a_drop(mg400_emulator, mg400_arm):
    target = mg400_arm.pose().offset(dz_mm=5)
    mg400_emulator.drop_connections()
    with mg400_arm._cv:
        assert mg400_arm._cv.wait_for(lambda: mg400_arm._lost is not None, timeout=2.0)
    with pytest.raises(ConnectionLost, match="feedback connection"):
        mg400_arm.state()
    assert mg400_arm.wait_for_feedback(1)  # the feedback link is back; the motion link still dropped
    with pytest.raises(ConnectionLost, match="reconnected, the command was not re-sent"):
        mg400_arm.move_to(target, 20)
    assert not any(r.startswith("MovL") for r in mg400_emulator.log)  # lost with the link, never re-sent


def test_an_unreachable_robot_is_a_connection_error():
    with MG400Emulator() as emu:
        settings = arm_settings(emu)
    with pytest.raises(ConnectionLost) as e:
        MG400Arm(settings).connect()
    assert str(e.value).startswith(f"arm (MG400 127.0.0.1): cannot connect to the dashboard port "
                                   f"{settings.dashboard_port}")
