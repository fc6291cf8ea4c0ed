"""`vfgrasp doctor`: probe each device of a hardware cell config and say, in plain words, what was
found (model, firmware, mode, errors, intrinsics) and what is wrong. Probes are read-only: no
servo is configured, the arm is neither enabled nor moved.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from drivers.dynamixel_hand import DynamixelHand
from drivers.hardware import HardwareConfig, make_camera, parse_hardware_config
from drivers.mg400 import MG400Arm
from drivers.mg400_protocol import Feedback
from drivers.realsense import PlaybackSettings, list_devices
from vfgrasp_bt.core.errors import CellConfigError, DependencyNotInstalled, DeviceError


@dataclass
class DeviceReport:
    device: str
    summary: str
    found: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems


def _guard(device: str, summary: str, probe: Callable[[DeviceReport], None],
           hint: Callable[[str], str]) -> DeviceReport:
    report = DeviceReport(device, summary)
    try:
        probe(report)
    except (DeviceError, DependencyNotInstalled) as e:
        text = e.message if isinstance(e, DeviceError) else str(e)
        report.problems.append(f"{text}. {hint(text)}".rstrip(". ") + ".")
    return report


def probe_camera(hw: HardwareConfig) -> DeviceReport:
    s = hw.camera
    if isinstance(s, PlaybackSettings):
        summary = f"recording {s.path}"
    else:
        summary = f"RealSense serial {s.serial or '(any)'} at {s.width}x{s.height} {s.fps} fps"

    def probe(r: DeviceReport) -> None:
        if not isinstance(s, PlaybackSettings):
            devices = list_devices()
            if not devices:
                r.problems.append("no RealSense camera is connected. Check the USB 3 cable and that "
                                  "no other program holds the camera")
                return
            for d in devices:
                r.found.append(f"{d['name']}, serial {d['serial']}, firmware {d['firmware']}, USB {d['usb']}")
            if s.serial and s.serial not in [d["serial"] for d in devices]:
                r.problems.append(f"no camera with serial {s.serial}; the config must name one of the above")
                return
        cam = make_camera(s)
        cam.start()
        try:
            f = cam.read(2.0)
        finally:
            cam.stop()
        i = f.intrinsics
        r.found.append(f"frames {i.width}x{i.height}, depth scale {f.depth_scale_m:g} m per unit")
        r.found.append(f"intrinsics fx {i.fx:.1f} fy {i.fy:.1f} ppx {i.ppx:.1f} ppy {i.ppy:.1f}, "
                       f"distortion {', '.join(f'{c:g}' for c in i.coeffs)}")
        valid = float((f.depth > 0).mean())
        if valid < 0.2:
            r.problems.append(f"only {valid:.0%} of depth pixels are valid: is the lens covered, or the "
                              "scene closer than the minimum range (7 cm on the D405)?")

    return _guard("camera", summary, probe, lambda t: "")


def probe_hand(hw: HardwareConfig) -> DeviceReport:
    s = hw.hand

    def probe(r: DeviceReport) -> None:
        hand = DynamixelHand(s)
        try:
            for finger in hand.fingers:
                try:
                    (info,) = hand.probe((finger,))
                except DeviceError as e:
                    r.problems.append(f"{finger} finger: {e.message}. {hint(e.message)}".rstrip(". ") + ".")
                    continue
                r.found.append(
                    f"{info.finger}: id {info.servo_id} {info.model} (model {info.model_number}), firmware "
                    f"{info.firmware}, mode {info.operating_mode}, torque {'on' if info.torque_on else 'off'}, "
                    f"{info.temperature_c} C, {info.voltage_v:.1f} V, hardware error: "
                    f"{info.hardware_error or 'none'}")
                if info.model != s.model:
                    r.problems.append(f"{info.finger} finger (id {info.servo_id}) is a {info.model}, the config "
                                      f"says {s.model}")
                if info.hardware_error:
                    r.problems.append(f"{info.finger} finger (id {info.servo_id}) reports {info.hardware_error}; "
                                      "find the cause, then reboot the servo")
                if info.temperature_c > s.temperature_guard_c:
                    r.problems.append(f"{info.finger} finger is at {info.temperature_c} C, over the "
                                      f"{s.temperature_guard_c:g} C guard: let it cool")
                if not 10.0 <= info.voltage_v <= 14.8:
                    r.problems.append(f"{info.finger} finger sees {info.voltage_v:.1f} V; XM430 servos want "
                                      "11.1-14.8 V (12 V nominal)")
            if hand.retry_count:
                r.found.append(f"{hand.retry_count} retried transactions during the probe")
        finally:
            hand.close()

    def hint(text: str) -> str:
        if "no status packet" in text:
            return "The servo is silent: check its power, the cable, its id and the baud rate"
        if "cannot open" in text:
            return "Check that the U2D2 is plugged in and that you may open the port (dialout group)"
        return ""

    return _guard("hand", f"Dynamixel bus {s.port} at {s.baud} baud", probe, hint)


def probe_arm(hw: HardwareConfig) -> DeviceReport:
    s = hw.arm

    def probe(r: DeviceReport) -> None:
        p = MG400Arm(s).probe()
        r.found.append(f"robot mode {p.robot_mode} ({p.mode_name}), pose x {p.pose.x_mm:.1f} y {p.pose.y_mm:.1f} "
                       f"z {p.pose.z_mm:.1f} mm r {p.pose.r_deg:.1f} deg")
        if isinstance(p.feedback, Feedback):
            fb = p.feedback
            kind = "MG400" if fb.robot_type == 1 else f"robot type {fb.robot_type}"
            r.found.append(f"feedback ok: {kind}, {'enabled' if fb.enabled else 'not enabled'}, "
                           f"speed scaling {fb.speed_scaling:.0%}")
        else:
            r.problems.append(f"{p.feedback}; the real-time stream is needed to know when moves arrive")
        if p.robot_mode == 9:
            r.problems.append(f"the robot is in error mode: {p.errors}. Fix the cause (see the DOBOT "
                              "alarm list), then clear it (ClearError) from DobotStudio or the dashboard")
        elif p.robot_mode == 4:
            r.found.append("the arm is disabled; it is enabled when a run connects")

    def hint(text: str) -> str:
        if "cannot connect" in text:
            return (f"Is the controller on, and is this computer on its network "
                    f"(the MG400 answers at {s.host})?")
        return ""

    return _guard("arm", f"MG400 at {s.host}", probe, hint)


def diagnose(config: Mapping[str, Any]) -> list[DeviceReport]:
    """Probe every device of a hardware cell config (raises CellConfigError for a bad config)."""
    if config.get("kind") != "hardware":
        raise CellConfigError.at(str(config.get("_path", "<cell>")),
                                 f"vfgrasp doctor probes real devices; this cell is kind "
                                 f"'{config.get('kind')}', not 'hardware'", key="kind")
    hw = parse_hardware_config(config)
    return [probe_camera(hw), probe_hand(hw), probe_arm(hw)]


def format_reports(reports: list[DeviceReport]) -> str:
    lines = []
    for r in reports:
        lines.append(f"{r.device:<7}{'ok' if r.ok else 'PROBLEM':<9}{r.summary}")
        lines += [f"{'':16}{x}" for x in r.found]
        lines += [f"{'':16}problem: {x}" for x in r.problems]
    bad = [r.device for r in reports if not r.ok]
    lines.append("all devices answer correctly" if not bad else f"problems with: {', '.join(bad)}")
    return "\n".join(lines)
