"""Dynamixel Protocol 2.0 as the T-42 driver uses it: the control table, the 9-byte state block
one sync read returns, status and hardware error codes, the supported servo models, and
dynamixel-sdk with its byte-stuffing removal fixed (docs/hardware.md §2, §5).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from vfgrasp_bt.core.errors import DependencyNotInstalled

# Control table (X-series and MX(2.0) share these addresses; docs/hardware.md §2)
ADDR_MODEL_NUMBER, ADDR_FIRMWARE, ADDR_RETURN_DELAY, ADDR_OPERATING_MODE = 0, 6, 9, 11
ADDR_CURRENT_LIMIT, ADDR_TORQUE_ENABLE, ADDR_HARDWARE_ERROR = 38, 64, 70
ADDR_GOAL_CURRENT, ADDR_PROFILE_VELOCITY, ADDR_GOAL_POSITION = 102, 112, 116
ADDR_MOVING, ADDR_PRESENT_CURRENT, ADDR_PRESENT_POSITION = 122, 126, 132
ADDR_PRESENT_VOLTAGE, ADDR_PRESENT_TEMPERATURE = 144, 146
ADDR_INDIRECT_ADDRESS, ADDR_INDIRECT_DATA = 168, 224

# What one sync read returns, through the indirect map: (name, source address, size)
STATE_LAYOUT: tuple[tuple[str, int, int], ...] = (
    ("hardware_error", ADDR_HARDWARE_ERROR, 1),
    ("moving", ADDR_MOVING, 1),
    ("current", ADDR_PRESENT_CURRENT, 2),
    ("position", ADDR_PRESENT_POSITION, 4),
    ("temperature", ADDR_PRESENT_TEMPERATURE, 1),
)
STATE_BYTES = sum(size for _, _, size in STATE_LAYOUT)

OPERATING_MODES = {"current": 0, "velocity": 1, "position": 3, "extended_position": 4,
                   "current_based_position": 5, "pwm": 16}
MODE_NAMES = {v: k for k, v in OPERATING_MODES.items()}

HARDWARE_ERROR_BITS = {0: "input voltage", 2: "overheating", 3: "motor encoder",
                       4: "electrical shock", 5: "overload"}
STATUS_ERRORS = {1: "result fail", 2: "instruction error", 3: "CRC error", 4: "data range error",
                 5: "data length error", 6: "data limit error", 7: "access error"}
ERRBIT_ALERT = 0x80


@dataclass(frozen=True)
class ServoModel:
    """A servo model: its model number and the Present / Goal Current unit and range."""

    name: str
    number: int
    current_ma_per_lsb: float
    max_current_lsb: int


# Model numbers and current units from the ROBOTIS e-manual (XM430 in docs/hardware.md §2; the others
# not checked against hardware).
MODELS: dict[str, ServoModel] = {m.name: m for m in (
    ServoModel("XM430-W350", 1020, 2.69, 1193),
    ServoModel("XM430-W210", 1030, 2.69, 1193),
    ServoModel("XM540-W270", 1120, 2.69, 2047),
    ServoModel("MX-64", 311, 3.36, 1941),
    ServoModel("MX-106", 321, 3.36, 2047),
)}
MODEL_BY_NUMBER = {m.number: m for m in MODELS.values()}
KNOWN_OTHER_MODELS = {30: "MX-28 (no current sensing: not supported)", 12: "AX-12 (Protocol 1 only)"}


def decode_hardware_error(bits: int) -> str:
    """The Hardware Error Status bits by name, e.g. "overload (bit 5)"."""
    names = [f"{name} (bit {b})" for b, name in HARDWARE_ERROR_BITS.items() if bits & (1 << b)]
    unknown = bits & ~sum(1 << b for b in HARDWARE_ERROR_BITS)
    if unknown:
        names.append(f"unknown bits 0x{unknown:02x}")
    return ", ".join(names)


def signed(value: int, size: int) -> int:
    """A `size`-byte register value as two's complement (the SDK returns it unsigned)."""
    bits = 8 * size
    return value - (1 << bits) if value & (1 << (bits - 1)) else value


def import_sdk() -> Any:
    """dynamixel_sdk, or DependencyNotInstalled naming the package to install."""
    try:
        import dynamixel_sdk
    except ImportError as e:
        raise DependencyNotInstalled(
            f"the Dynamixel hand needs dynamixel-sdk, in the lab extra: pip install 'vfgrasp-bt[lab]' ({e})") from None
    return dynamixel_sdk


def make_packet_handler(sdk: Any) -> Any:
    """Protocol 2.0 handler with the SDK's byte-stuffing removal fixed (docs/hardware.md §5).

    dynamixel-sdk 4.1.0 compares against bytes it has already shifted, so a reply holding one
    stuffed FF FF FD followed later by FF FD FD comes back corrupted (with a valid CRC).
    """

    class FixedProtocol2PacketHandler(sdk.Protocol2PacketHandler):
        def removeStuffing(self, packet: list[int]) -> list[int]:
            length_in = packet[5] | (packet[6] << 8)
            body, crc = packet[7:7 + length_in - 2], packet[7 + length_in - 2:7 + length_in]
            out: list[int] = []
            i = 0
            while i < len(body):
                out.append(body[i])
                if (body[i] == 0xFD and len(out) >= 3 and out[-3] == 0xFF and out[-2] == 0xFF
                        and i + 1 < len(body) and body[i + 1] == 0xFD):
                    i += 1
                i += 1
            packet[7:] = out + list(crc)
            length_out = len(out) + 2
            packet[5], packet[6] = length_out & 0xFF, length_out >> 8
            return packet

    return FixedProtocol2PacketHandler()

