"""The Dynamixel bus emulator lives in `drivers/dynamixel_emulator.py` so that `vfgrasp bench hand`
works from an installed copy; tests import it from here or from there."""

from drivers.dynamixel_emulator import *  # noqa: F403
from drivers.dynamixel_emulator import DynamixelEmulator, Servo, crc16, packet, stuff, unstuff

__all__ = ["DynamixelEmulator", "Servo", "crc16", "packet", "stuff", "unstuff"]
