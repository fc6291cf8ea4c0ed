"""The MG400 protocol layer: replies, ErrorIDs, number formatting and the feedback packet (built by
the loopback emulator)."""

from __future__ import annotations

import pytest

from drivers.mg400_protocol import Reply, describe_error_id, format_number, parse_feedback, parse_reply
from drivers.testing.mg400_emulator import TEST_VALUE
from vfgrasp_bt.core.types import Pose


def test_a_reply_is_parsed_with_its_values():
    assert parse_reply("0,{},MovL(-500,100,200,150);") == Reply(0, "", "MovL")
    mode = parse_reply("0,{5},RobotMode();")
    assert mode is not None and mode.numbers() == [5.0]
    errors = parse_reply("0,{[[22,-3],[],[],[],[]]},GetErrorID();")
    assert errors is not None and errors.numbers() == [22.0, -3.0]
    assert parse_reply("garbage") is None


def test_error_ids_are_described():
    assert describe_error_id(-10000) == "unknown command"
    assert describe_error_id(-20000) == "wrong parameter count"
    assert describe_error_id(-30002) == "parameter 2 has the wrong type"
    assert describe_error_id(-40003) == "parameter 3 is out of range"
    assert describe_error_id(-7) == "unknown error"


def test_numbers_have_six_decimals_like_the_vendor_client():
    assert format_number(350) == "350.000000"
    assert format_number(-0.5) == "-0.500000"


def test_feedback_parse_checks_the_test_value(mg400_emulator):
    fb = parse_feedback(mg400_emulator.packet())
    assert fb.robot_type == 1 and fb.pose == Pose(300, 0, 100, 0)
    bad = bytearray(mg400_emulator.packet())
    bad[48:56] = (TEST_VALUE ^ 1).to_bytes(8, "little")
    with pytest.raises(ValueError, match="TestValue"):
        parse_feedback(bytes(bad))
    with pytest.raises(ValueError, match="1439 bytes"):
        parse_feedback(bytes(bad[:-1]))
