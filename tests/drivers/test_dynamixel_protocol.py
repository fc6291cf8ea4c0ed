"""The Dynamixel protocol layer without a bus: error decoding, register signs, the SDK import, and
the fixed byte-stuffing removal on a packet built by the emulator's encoder."""

from __future__ import annotations

import sys

import pytest

from drivers.dynamixel_protocol import (
    MODEL_BY_NUMBER,
    MODELS,
    STATE_BYTES,
    decode_hardware_error,
    import_sdk,
    make_packet_handler,
    signed,
)
from drivers.testing.dynamixel_emulator import packet
from vfgrasp_bt.core.errors import DependencyNotInstalled


def test_hardware_error_bits_are_named_and_unknown_bits_shown():
    assert decode_hardware_error(1 << 5) == "overload (bit 5)"
    assert decode_hardware_error(1 | 1 << 2) == "input voltage (bit 0), overheating (bit 2)"
    assert decode_hardware_error(1 << 1 | 1 << 3) == "motor encoder (bit 3), unknown bits 0x02"
    assert decode_hardware_error(0) == ""


def test_registers_are_twos_complement():
    assert signed(0xFFFF, 2) == -1
    assert signed(0x7FFF, 2) == 0x7FFF
    assert signed(0xFFFFFF38, 4) == -200
    assert signed(200, 4) == 200


def test_the_state_block_and_the_models():
    assert STATE_BYTES == 9  # error 1 + moving 1 + current 2 + position 4 + temperature 1
    assert MODELS["XM430-W350"].number == 1020 and MODELS["XM430-W350"].current_ma_per_lsb == 2.69
    assert MODEL_BY_NUMBER[1020].name == "XM430-W350"


def test_missing_sdk_names_the_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "dynamixel_sdk", None)
    with pytest.raises(DependencyNotInstalled, match=r"in the lab extra: pip install 'vfgrasp-bt\[lab\]'"):
        import_sdk()


def test_stuffing_removal_restores_a_reply_the_sdk_handler_corrupts():
    # status of id 1: 0x55, no error, data FF FF FD 00 FF FD FD 00 (one stuffed FF FF FD, then FF FD FD)
    body = bytes([0x55, 0x00, 0xFF, 0xFF, 0xFD, 0x00, 0xFF, 0xFD, 0xFD, 0x00])
    wire = list(packet(1, body))
    sdk = import_sdk()
    fixed = make_packet_handler(sdk).removeStuffing(list(wire))
    length = fixed[5] | fixed[6] << 8
    assert bytes(fixed[7:7 + length - 2]) == body
    assert length == len(body) + 2
    broken = sdk.Protocol2PacketHandler().removeStuffing(list(wire))
    assert bytes(broken[7:7 + len(body)]) != body
