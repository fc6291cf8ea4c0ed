"""Driver settings and cell config text pointing at running emulators."""

from __future__ import annotations

from pathlib import Path

from drivers.dynamixel_hand import DynamixelHandSettings, FingerCalibration
from drivers.mg400 import MG400Settings
from drivers.testing.dynamixel_emulator import DynamixelEmulator
from drivers.testing.mg400_emulator import MG400Emulator

OPEN_COUNTS, CLOSED_COUNTS = 205, 3071
"""The emulated fingers' open and closed encoder counts (Yale's 0.05 and 0.75 of a turn)."""

def hand_settings(port: str, **kw) -> DynamixelHandSettings:
    fingers = {"left": FingerCalibration(1, OPEN_COUNTS, CLOSED_COUNTS),
               "right": FingerCalibration(2, OPEN_COUNTS, CLOSED_COUNTS)}
    # a loaded 2-core machine can starve the emulator thread past the SDK's ~34 ms reply deadline
    # several times in a row (docs/hardware.md §5): more retries here, still counted by the tests
    kw.setdefault("retries", 5)
    return DynamixelHandSettings(port=port, fingers=fingers, **kw)


def arm_settings(emu: MG400Emulator, **kw) -> MG400Settings:
    base = dict(host="127.0.0.1", dashboard_port=emu.ports["dashboard"], motion_port=emu.ports["motion"],
                feedback_port=emu.ports["feedback"], speed_factor=100, reconnect_delay_s=0.0)
    base.update(kw)
    return MG400Settings(**base)


def lab_config_text(bus: DynamixelEmulator, robot: MG400Emulator, recording: Path) -> str:
    """A hardware cell config pointing at the emulators and a recording."""
    return f"""kind: hardware
cell: emulated
camera:
  driver: playback
  path: {recording}
hand:
  driver: dynamixel
  port: {bus.port}
  baud: 1000000
  retries: 5
  fingers:
    left: {{id: 1, open_counts: {OPEN_COUNTS}, closed_counts: {CLOSED_COUNTS}}}
    right: {{id: 2, open_counts: {OPEN_COUNTS}, closed_counts: {CLOSED_COUNTS}}}
arm:
  driver: mg400
  host: 127.0.0.1
  dashboard_port: {robot.ports['dashboard']}
  motion_port: {robot.ports['motion']}
  feedback_port: {robot.ports['feedback']}
  speed_factor: 100
  connect_timeout_s: 1.0
  reconnect_attempts: 1
  reconnect_delay_s: 0.0
feeder: {{driver: none}}
safe_state: {{hand: hold, current_ma: 150}}
"""
