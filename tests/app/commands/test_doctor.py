"""`vfgrasp doctor` against the emulators: every device reported, a stopped one named."""

from __future__ import annotations

from drivers.testing.settings import lab_config_text
from vfgrasp_bt.app import cli


def write(tmp_path, dynamixel_bus, mg400_emulator, realsense_recording):
    path = tmp_path / "emulated.yaml"
    path.write_text(lab_config_text(dynamixel_bus, mg400_emulator, realsense_recording))
    return path


def test_reports_every_device_correctly(dynamixel_bus, mg400_emulator, realsense_recording, tmp_path, capsys):
    path = write(tmp_path, dynamixel_bus, mg400_emulator, realsense_recording)
    assert cli.main(["doctor", "--cell", str(path)]) == 0
    out = capsys.readouterr().out
    assert "camera ok" in out.replace("  ", " ").replace("  ", " ")
    assert "frames 64x48, depth scale 0.0001 m per unit" in out
    assert "intrinsics fx 50.0 fy 50.0 ppx 31.5 ppy 23.5" in out
    assert ("left: id 1 XM430-W350 (model 1020), firmware 48, mode position, torque off, 30 C, 12.0 V, "
            "hardware error: none") in out
    assert "robot mode 4 (disabled), pose x 300.0 y 0.0 z 100.0 mm r 0.0 deg" in out
    assert "feedback ok: MG400, not enabled" in out
    assert out.rstrip().endswith("all devices answer correctly")
    assert mg400_emulator.mode == 4 and not mg400_emulator.enabled  # read-only: nothing enabled or moved


def test_names_the_one_stopped_emulator(dynamixel_bus, mg400_emulator, realsense_recording, tmp_path, capsys):
    path = write(tmp_path, dynamixel_bus, mg400_emulator, realsense_recording)
    mg400_emulator.stop()
    assert cli.main(["doctor", "--cell", str(path)]) == 2
    out = capsys.readouterr().out
    assert out.rstrip().endswith("problems with: arm")
    assert (f"problem: cannot connect to the dashboard port {mg400_emulator.ports['dashboard']}: Connection refused. "
            "Is the controller on, and is this computer on its network (the MG400 answers at 127.0.0.1)?") in out


def test_reports_a_silent_servo_and_an_alarm(dynamixel_bus, mg400_emulator, realsense_recording, tmp_path, capsys):
    path = write(tmp_path, dynamixel_bus, mg400_emulator, realsense_recording)
    del dynamixel_bus.servos[2]
    dynamixel_bus.servos[1].alert(1 << 2)
    mg400_emulator.inject_error([22])
    assert cli.main(["doctor", "--cell", str(path)]) == 2
    out = capsys.readouterr().out
    assert "problem: left finger (id 1) reports overheating (bit 2); find the cause, then reboot the servo" in out
    assert ("problem: right finger: ping: no status packet after 6 tries (check power, cable, id and baud rate). "
            "The servo is silent: check its power, the cable, its id and the baud rate.") in out
    assert "problem: the robot is in error mode: GetErrorID codes [22]" in out
    assert out.rstrip().endswith("problems with: hand, arm")


def test_a_bad_config_exits_1(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("kind: hardware\ncamera: {driver: nope}\n")
    assert cli.main(["doctor", "--cell", str(path)]) == 1
    assert f"error: {path}:2:18 camera.driver must be one of realsense, playback, got 'nope'" in \
        capsys.readouterr().err
