"""The Dynamixel Protocol 2.0 emulator itself, driven with raw bytes over its pty: CRC check
values from docs/hardware.md §2, byte stuffing, status errors, sync read/write and scripted faults."""

from __future__ import annotations

import os
import select
from collections.abc import Iterator

import pytest

from drivers.testing import dynamixel_emulator as dx
from drivers.testing.dynamixel_emulator import DynamixelEmulator, Servo, crc16, packet, stuff, unstuff


@pytest.fixture
def bus() -> Iterator[tuple[DynamixelEmulator, int]]:
    emu = DynamixelEmulator([Servo(1), Servo(2)])
    fd = os.open(emu.port, os.O_RDWR | os.O_NOCTTY)
    try:
        yield emu, fd
    finally:
        os.close(fd)
        emu.close()


def read_exact(fd: int, n: int, timeout_s: float = 2.0) -> bytes:
    out = b""
    while len(out) < n:
        ready, _, _ = select.select([fd], [], [], timeout_s)
        assert ready, f"no reply: got {out.hex(' ')} of {n} bytes"
        out += os.read(fd, n - len(out))
    return out


def read_status(fd: int) -> tuple[int, int, bytes, bytes]:
    """(id, error byte, params, raw packet) of the next status packet; checks header and CRC."""
    head = read_exact(fd, 7)
    assert head[:4] == dx.HEADER
    length = int.from_bytes(head[5:7], "little")
    raw = head + read_exact(fd, length)
    assert crc16(raw[:-2]) == int.from_bytes(raw[-2:], "little"), f"bad CRC in {raw.hex(' ')}"
    body = unstuff(raw[7:-2])
    assert body[0] == dx.INST_STATUS
    return raw[4], body[1], body[2:], raw


def send(fd: int, servo_id: int, inst: int, params: bytes = b"") -> None:
    os.write(fd, packet(servo_id, bytes([inst]) + params))


def read_req(addr: int, size: int) -> bytes:
    return addr.to_bytes(2, "little") + size.to_bytes(2, "little")


def test_crc_check_values_from_the_reference():
    ping = packet(1, bytes([dx.INST_PING]))
    assert ping == bytes.fromhex("ff ff fd 00 01 03 00 01 19 4e")
    read = packet(1, bytes([dx.INST_READ]) + read_req(132, 4))
    assert read == bytes.fromhex("ff ff fd 00 01 07 00 02 84 00 04 00 1d 15")
    assert crc16(b"") == 0


def test_byte_stuffing_round_trips_and_counts_in_the_length():
    body = bytes([0x03, 0xFF, 0xFF, 0xFD, 0x01, 0xFF, 0xFF, 0xFD, 0xFD])
    assert stuff(body) == bytes([0x03, 0xFF, 0xFF, 0xFD, 0xFD, 0x01, 0xFF, 0xFF, 0xFD, 0xFD, 0xFD])
    assert unstuff(stuff(body)) == body
    assert stuff(b"\xff\xfd\xfd") == b"\xff\xfd\xfd"  # only after FF FF
    pkt = packet(1, body)
    assert int.from_bytes(pkt[5:7], "little") == len(stuff(body)) + 2


def test_ping_answers_model_and_firmware(bus):
    emu, fd = bus
    send(fd, 1, dx.INST_PING)
    sid, err, params, raw = read_status(fd)
    assert (sid, err) == (1, 0)
    assert params == (1020).to_bytes(2, "little") + bytes([48])
    assert int.from_bytes(raw[5:7], "little") == len(params) + 4
    assert emu.servos[1].received == [dx.INST_PING]


def test_broadcast_ping_answers_every_servo(bus):
    _, fd = bus
    send(fd, dx.BROADCAST_ID, dx.INST_PING)
    assert [read_status(fd)[0] for _ in range(2)] == [1, 2]


def test_read_present_position_and_write_goal(bus):
    emu, fd = bus
    send(fd, 1, dx.INST_READ, read_req(dx.PRESENT_POSITION, 4))
    _, err, params, _ = read_status(fd)
    assert err == 0 and int.from_bytes(params, "little") == 2048
    send(fd, 2, dx.INST_WRITE, dx.GOAL_POSITION.to_bytes(2, "little") + (3000).to_bytes(4, "little"))
    assert read_status(fd)[:2] == (2, 0)
    assert emu.servos[2].goal_position == 3000


def test_stuffed_payload_is_unstuffed_before_it_is_applied(bus):
    emu, fd = bus
    value = bytes([0xFF, 0xFF, 0xFD, 0x00])  # goal position bytes that need stuffing
    send(fd, 1, dx.INST_WRITE, dx.GOAL_POSITION.to_bytes(2, "little") + value)
    assert read_status(fd)[1] == 0
    assert bytes(emu.servos[1].table[dx.GOAL_POSITION:dx.GOAL_POSITION + 4]) == value
    send(fd, 1, dx.INST_READ, read_req(dx.GOAL_POSITION, 4))
    _, _, params, raw = read_status(fd)
    assert params == value and b"\xff\xff\xfd\xfd" in raw  # the reply is stuffed too


def test_status_error_codes(bus):
    emu, fd = bus
    send(fd, 1, dx.INST_READ, b"\x84\x00")
    assert read_status(fd)[1] == dx.ERR_DATA_LENGTH
    send(fd, 1, dx.INST_READ, read_req(698, 4))
    assert read_status(fd)[1] == dx.ERR_DATA_RANGE
    send(fd, 1, 0x55)
    assert read_status(fd)[1] == dx.ERR_INSTRUCTION
    send(fd, 1, dx.INST_WRITE, dx.OPERATING_MODE.to_bytes(2, "little") + b"\x02")
    assert read_status(fd)[1] == dx.ERR_DATA_RANGE
    emu.servos[1].table[dx.TORQUE_ENABLE] = 1
    send(fd, 1, dx.INST_WRITE, dx.ID.to_bytes(2, "little") + b"\x05")
    assert read_status(fd)[1] == dx.ERR_ACCESS  # EEPROM with torque on
    assert emu.servos[1].get(dx.ID, 1) == 1


def test_bad_crc_gets_a_crc_error_status(bus):
    emu, fd = bus
    pkt = bytearray(packet(1, bytes([dx.INST_PING])))
    pkt[-1] ^= 0xFF
    os.write(fd, bytes(pkt))
    assert read_status(fd)[:2] == (1, dx.ERR_CRC)
    assert emu.crc_errors_in == 1


def test_alert_bit_is_set_until_reboot_and_torque_stays_off(bus):
    emu, fd = bus
    emu.servos[1].table[dx.TORQUE_ENABLE] = 1
    with emu.lock:
        emu.servos[1].alert(1 << 5)
    send(fd, 1, dx.INST_PING)
    assert read_status(fd)[1] == dx.ERRBIT_ALERT
    send(fd, 1, dx.INST_WRITE, dx.TORQUE_ENABLE.to_bytes(2, "little") + b"\x01")
    assert read_status(fd)[1] == dx.ERRBIT_ALERT | dx.ERR_ACCESS
    send(fd, 1, dx.INST_READ, read_req(dx.HARDWARE_ERROR, 1))
    assert read_status(fd)[2] == bytes([1 << 5])
    send(fd, 1, dx.INST_REBOOT)
    assert read_status(fd)[1] == dx.ERRBIT_ALERT  # the reply is sent before the reboot
    send(fd, 1, dx.INST_WRITE, dx.TORQUE_ENABLE.to_bytes(2, "little") + b"\x01")
    assert read_status(fd)[1] == 0
    assert emu.servos[1].torque_on and emu.servos[1].hardware_error == 0


def test_sync_write_has_no_reply_and_sets_each_servo(bus):
    emu, fd = bus
    params = dx.GOAL_POSITION.to_bytes(2, "little") + (4).to_bytes(2, "little")
    params += bytes([1]) + (1000).to_bytes(4, "little") + bytes([2]) + (2500).to_bytes(4, "little")
    send(fd, dx.BROADCAST_ID, dx.INST_SYNC_WRITE, params)
    assert emu.wait_until(lambda: emu.sync_writes == 1)
    assert (emu.servos[1].goal_position, emu.servos[2].goal_position) == (1000, 2500)
    send(fd, 1, dx.INST_PING)  # the next bytes on the bus are the ping's: sync write sent nothing
    assert read_status(fd)[:2] == (1, 0)


def test_sync_read_answers_one_status_per_id(bus):
    emu, fd = bus
    emu.servos[2].put(dx.PRESENT_POSITION, 4, 1234)
    send(fd, dx.BROADCAST_ID, dx.INST_SYNC_READ, read_req(dx.PRESENT_POSITION, 4) + bytes([2, 1, 9]))
    first, second = read_status(fd), read_status(fd)
    assert (first[0], int.from_bytes(first[2], "little")) == (2, 1234)
    assert (second[0], int.from_bytes(second[2], "little")) == (1, 2048)
    assert emu.sync_reads == 1


def test_auto_step_moves_once_per_sync_read():
    emu = DynamixelEmulator([Servo(1)], auto_step=True)
    fd = os.open(emu.port, os.O_RDWR | os.O_NOCTTY)
    try:
        s = emu.servos[1]
        s.table[dx.TORQUE_ENABLE] = 1
        s.put(dx.GOAL_POSITION, 4, 2148)
        for expected in (2088, 2128, 2148):
            send(fd, dx.BROADCAST_ID, dx.INST_SYNC_READ, read_req(dx.PRESENT_POSITION, 4) + b"\x01")
            assert int.from_bytes(read_status(fd)[2], "little") == expected
    finally:
        os.close(fd)
        emu.close()


def test_indirect_addressing_maps_data_to_the_table(bus):
    _, fd = bus
    send(fd, 1, dx.INST_WRITE, dx.INDIRECT_ADDRESS.to_bytes(2, "little") +
         dx.PRESENT_TEMPERATURE.to_bytes(2, "little"))
    assert read_status(fd)[1] == 0
    send(fd, 1, dx.INST_READ, read_req(dx.INDIRECT_DATA, 1))
    assert read_status(fd)[2] == bytes([30])


def test_drop_answers_nothing_then_recovers(bus):
    emu, fd = bus
    emu.drop(1, 2)
    send(fd, 1, dx.INST_PING)
    send(fd, 1, dx.INST_PING)
    send(fd, 2, dx.INST_PING)
    assert read_status(fd)[0] == 2  # servo 1's two replies were dropped
    send(fd, 1, dx.INST_PING)
    assert read_status(fd)[:2] == (1, 0)
    assert emu.servos[1].received == [dx.INST_PING] * 3


def test_corrupt_sends_one_reply_with_a_bad_crc(bus):
    emu, fd = bus
    emu.corrupt(1)
    send(fd, 1, dx.INST_PING)
    raw = read_exact(fd, 10)
    raw += read_exact(fd, 4)
    assert raw[:10] == bytes.fromhex("ff ff fd 00 01 07 00 55 00 fc")  # framed as usual ...
    assert crc16(raw[:-2]) != int.from_bytes(raw[-2:], "little")  # ... but the CRC is wrong
    send(fd, 1, dx.INST_PING)
    assert read_status(fd)[:2] == (1, 0)


def test_an_unknown_id_is_silent(bus):
    _, fd = bus
    send(fd, 7, dx.INST_PING)
    send(fd, 2, dx.INST_PING)
    assert read_status(fd)[0] == 2


def test_servo_model_stops_at_an_obstacle_and_loads_up():
    s = Servo(1, obstacle_counts=2100)
    s.table[dx.TORQUE_ENABLE] = 1
    s.put(dx.GOAL_POSITION, 4, 2300)
    for _ in range(5):
        s.step()
    assert s.position == 2100
    assert s.get(dx.PRESENT_CURRENT, 2, signed=True) == int(2.0 * (2300 - 2100))
    assert s.get(dx.MOVING, 1) == 0
    s.table[dx.TORQUE_ENABLE] = 0
    s.step()
    assert s.get(dx.PRESENT_CURRENT, 2) == 0


def test_goal_current_is_clamped_to_the_current_limit():
    s = Servo(1)
    assert s.write_bytes(dx.GOAL_CURRENT, (2000).to_bytes(2, "little")) == 0
    assert s.goal_current == 1193


def test_current_register_writes_are_logged_and_the_held_current_replayed():
    s = Servo(1)
    s.table[dx.OPERATING_MODE] = 5
    assert s.write_bytes(dx.CURRENT_LIMIT, (400).to_bytes(2, "little")) == 0
    assert s.write_bytes(dx.GOAL_CURRENT, (900).to_bytes(2, "little")) == 0  # stored clamped to 400
    assert s.write_bytes(dx.TORQUE_ENABLE, bytes([1])) == 0
    assert s.write_bytes(dx.GOAL_CURRENT, (100).to_bytes(2, "little")) == 0
    assert s.write_bytes(dx.GOAL_POSITION, (1000).to_bytes(4, "little")) == 0  # not a current register
    assert [(w.register, w.value) for w in s.current_log] == [
        (dx.CURRENT_LIMIT, 400), (dx.GOAL_CURRENT, 400), (dx.TORQUE_ENABLE, 1), (dx.GOAL_CURRENT, 100)]
    assert s.held_currents() == [400, 100]
    s.alert(1 << 5)
    s.reboot()
    assert s.current_log[-2:] == [dx.RegisterWrite(dx.TORQUE_ENABLE, 0), dx.RegisterWrite(dx.GOAL_CURRENT, 400)]
    assert s.held_currents() == [400, 100]


def test_a_servo_torqued_before_its_goal_current_holds_the_power_on_current():
    s = Servo(1)
    s.table[dx.OPERATING_MODE] = 5
    s.write_bytes(dx.TORQUE_ENABLE, bytes([1]))
    assert s.held_currents() == [1193]
