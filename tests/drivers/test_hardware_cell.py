"""The hardware cell factory: config checks with file:line, and a cell on the emulators."""

from __future__ import annotations

import io

import pytest

from drivers.cell import load_cell_config, make_cell
from drivers.dynamixel_hand import DynamixelHand
from drivers.hardware import MonotonicClock, OperatorFeeder
from drivers.mg400 import MG400Arm
from drivers.realsense import PlaybackCamera, RealSenseCamera
from drivers.testing import conformance
from vfgrasp_bt.core.errors import CellConfigError


def test_the_documented_example_builds_without_touching_hardware():
    cell = make_cell("drivers/cells/lab.example.yaml")
    assert isinstance(cell.camera, RealSenseCamera) and cell.camera.settings.serial == "123456789012"
    assert isinstance(cell.hand, DynamixelHand) and cell.hand.settings.fingers["right"].servo_id == 2
    assert isinstance(cell.arm, MG400Arm) and cell.arm.settings.host == "192.168.1.6"
    assert isinstance(cell.clock, MonotonicClock) and isinstance(cell.feeder, OperatorFeeder)
    assert cell.safe_state.current_ma == 150.0
    from vfgrasp_bt.core.camera_mount import camera_in_hand_of

    mount = camera_in_hand_of(cell.config)
    assert mount is not None and mount.position_mm == (0.0, -95.0, 75.0), "the documented camera mount"


# a hardware config with mistakes, and the problems make_cell reports ({path}: the config's path)
BAD_CONFIGS = [
    pytest.param("kind: hardware\ncamera: {driver: playback, path: x.db3}\n"
                 "hand: {driver: dynamixel, port: /dev/null, fingers: {left: {id: 1}, right: {id: 2}}}\n"
                 "arm: {driver: mg400}\n"
                 "camera_in_hand: {position_mm: [0, -95]}\n",
                 ["{path}:5:17 camera_in_hand: position_mm and look_at_mm must be [x, y, z] in mm"],
                 id="a-bad-camera-mount"),
    pytest.param("kind: hardware\n"
                 "camera: {driver: realsens}\n"
                 "hand:\n"
                 "  driver: dynamixel\n"
                 "  port: /dev/ttyUSB0\n"
                 "  retires: 3\n"
                 "  current_limit_ma: lots\n"
                 "  fingers: {left: {id: 1}, right: {id: 1}}\n"
                 "arm: {driver: mg400, speed_factor: 300}\n",
                 ["{path}:2:18 camera.driver must be one of realsense, playback, got 'realsens'",
                  "{path}:6:3 unknown key 'hand.retires' (did you mean 'retries'?)",
                  "{path}:7:21 hand.current_limit_ma must be a number, got 'lots'",
                  "{path}:8:35 hand.fingers: both fingers use Dynamixel id 1",
                  "{path}:9:36 arm.speed_factor must be 1-100 %, got 300"],
                 id="every-problem-at-once"),
]


@pytest.mark.parametrize(("text", "problems"), BAD_CONFIGS)
def test_config_problems_are_reported_with_their_lines(tmp_path, text, problems):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(CellConfigError) as e:
        make_cell(load_cell_config(path))
    assert str(e.value).splitlines() == [p.format(path=path) for p in problems]


def test_relative_paths_are_relative_to_the_config(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("kind: hardware\ncamera: {driver: playback, path: rec/x.db3}\n"
                    "hand: {driver: dynamixel, port: /dev/null, fingers: {left: {id: 1}, right: {id: 2}}}\n"
                    "arm: {driver: mg400}\n")
    cell = make_cell(load_cell_config(path))
    assert isinstance(cell.camera, PlaybackCamera) and cell.camera.settings.path == str(tmp_path / "rec/x.db3")


def test_operator_feeder_asks_a_person():
    asked = []
    out = io.StringIO()
    feeder = OperatorFeeder("Place the sausage", ask=asked.append, out=out)
    feeder.request_object()
    feeder.remove_object()
    assert asked == ["[operator] Place the sausage: "] and "remove the item" in out.getvalue()


def test_a_cell_on_the_emulators_passes_conformance_and_goes_safe(dynamixel_bus, mg400_emulator, lab_cell):
    conformance.check_hand(lab_cell.hand, dynamixel_bus.step)
    conformance.check_arm(lab_cell.arm, lambda: lab_cell.arm.wait_for_feedback(1, 2.0))
    lab_cell.camera.stop()
    conformance.check_camera(lab_cell.camera)
    t0 = lab_cell.clock.now()
    assert lab_cell.hand.state().timestamp_s >= t0
    assert lab_cell.make_safe() == []
    assert "ResetRobot()" in mg400_emulator.log
    for s in dynamixel_bus.servos.values():
        assert dynamixel_bus.wait_until(lambda s=s: s.goal_current == int(150 // 2.69))
