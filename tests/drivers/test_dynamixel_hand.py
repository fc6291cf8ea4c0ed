"""The T-42 driver through the unmodified dynamixel-sdk against the pty servo emulator."""

from __future__ import annotations

import pytest

from drivers.dynamixel_hand import DynamixelHand, FingerCalibration
from drivers.dynamixel_protocol import import_sdk
from drivers.testing import conformance
from drivers.testing.dynamixel_emulator import (
    CURRENT_LIMIT,
    GOAL_CURRENT,
    GOAL_POSITION,
    HARDWARE_ERROR,
    OPERATING_MODE,
    PRESENT_CURRENT,
    PRESENT_POSITION,
    PRESENT_TEMPERATURE,
    RETURN_DELAY,
    TORQUE_ENABLE,
    DynamixelEmulator,
    Servo,
    crc16,
    packet,
    stuff,
    unstuff,
)
from drivers.testing.settings import hand_settings
from vfgrasp_bt.core.errors import ConnectionLost, DeviceFault, DeviceTimeout

SAFE_LSB = int(150 // 2.69)  # the cell's safe-state current limit in Goal Current units (rounded down)


def test_emulator_crc_and_stuffing_match_the_protocol():
    assert packet(1, bytes([0x01]))[-2:] == bytes([0x19, 0x4E])  # PING id 1 (docs/hardware.md §2)
    read = bytes([0x02, 132, 0, 4, 0])
    assert packet(1, read)[-2:] == bytes([0x1D, 0x15])
    raw = bytes([0xFF, 0xFF, 0xFD, 0x00, 0xFF, 0xFD, 0xFD, 0x00])
    assert stuff(raw) == bytes([0xFF, 0xFF, 0xFD, 0xFD, 0x00, 0xFF, 0xFD, 0xFD, 0x00])
    assert unstuff(stuff(raw)) == raw
    assert crc16(b"") == 0


def test_connect_pings_and_configures_both_servos(dynamixel_bus, dynamixel_hand):
    for sid in (1, 2):
        s = dynamixel_bus.servos[sid]
        assert dynamixel_bus.wait_until(lambda s=s: s.table[TORQUE_ENABLE] == 1)
        assert s.table[OPERATING_MODE] == 5  # current-based position
        assert s.get(CURRENT_LIMIT, 2) == 1000 // 2.69
        assert s.goal_current == 300 // 2.69
        assert s.table[RETURN_DELAY] == 0
        assert s.table[TORQUE_ENABLE] == 1
        assert s.goal_position == s.position  # no jump at connect
        assert s.received[0] == 0x01  # ping first


def test_passes_conformance(dynamixel_bus, dynamixel_hand):
    conformance.check_hand(dynamixel_hand, dynamixel_bus.step)
    assert dynamixel_hand.retry_count <= 5  # retries are counted; only a rare machine stall causes one here


def test_one_sync_write_and_one_sync_read_per_cycle(dynamixel_bus, dynamixel_hand):
    dynamixel_hand.command({"left": 0.4, "right": 0.6})
    dynamixel_hand.state()  # a round trip first: set-up writes (no reply) are all counted before `before`
    before = (dynamixel_bus.sync_writes, dynamixel_bus.sync_reads, dynamixel_bus.packets_in)
    retries = dynamixel_hand.retry_count
    for _ in range(5):
        dynamixel_bus.step()
        dynamixel_hand.state()
        dynamixel_hand.flush()
    dynamixel_hand.state()  # a round trip: everything sent before it has been handled
    # a machine stall can make the SDK time out and re-send a sync read (counted in retry_count)
    resent = dynamixel_hand.retry_count - retries
    bus = dynamixel_bus
    assert (bus.sync_writes - before[0], bus.sync_reads - before[1], bus.packets_in - before[2]) == (
        5, 6 + resent, 11 + resent)
    assert dynamixel_bus.servos[1].goal_position == round(205 + 0.4 * (3071 - 205))
    assert dynamixel_bus.servos[2].goal_position == round(205 + 0.6 * (3071 - 205))


def test_calibration_per_finger_including_a_mirrored_finger():
    with DynamixelEmulator([Servo(1), Servo(2)]) as emu:
        s = hand_settings(emu.port)
        s = type(s)(**{**s.__dict__, "fingers": {"left": FingerCalibration(1, 205, 3071),
                                                  "right": FingerCalibration(2, 3900, 1000)}})
        h = DynamixelHand(s)
        h.connect()
        h.command({"left": 1.0, "right": 0.25})
        h.flush()
        h.state()
        assert emu.servos[1].goal_position == 3071
        assert emu.servos[2].goal_position == 3900 - 725
        emu.step(100)
        st = h.state()
        assert st.closure("left") == pytest.approx(1.0)
        assert st.closure("right") == pytest.approx(0.25, abs=1e-3)
        h.close()


def test_contact_shows_as_positive_current_and_stops_the_finger(dynamixel_bus, dynamixel_hand):
    dynamixel_hand.open()
    dynamixel_hand.flush()
    dynamixel_hand.state()  # round trip: the sync write has been handled
    dynamixel_bus.step(100)
    dynamixel_bus.servos[1].obstacle_counts = 1500
    dynamixel_hand.command({"left": 0.9, "right": 0.1})
    dynamixel_hand.flush()
    dynamixel_hand.state()
    dynamixel_bus.step(200)
    st = dynamixel_hand.state()
    left = st.fingers["left"]
    assert left.closure == pytest.approx((1500 - 205) / 2866, abs=1e-3)
    assert left.current_ma == pytest.approx(300 // 2.69 * 2.69)  # capped by Goal Current
    assert not left.moving and st.fingers["right"].current_ma == 0.0


def test_a_missed_reply_is_retried_and_counted(dynamixel_bus, dynamixel_hand):
    before = dynamixel_hand.retry_count  # a machine stall can add a retry of its own (docs/hardware.md §5)
    dynamixel_bus.drop(1, 1)
    dynamixel_hand.state()
    dynamixel_bus.corrupt(2, 1)
    dynamixel_hand.state()
    assert dynamixel_hand.retry_count - before >= 2


def _fails_then_goes_safe(lab_cell, dynamixel_bus, mg400_emulator, error: type[Exception], message: str):
    """Reading the hand raises `error` with `message`; then the cell's safe state holds the fingers
    where they are at the safe current and resets the arm with nothing queued."""
    with pytest.raises(error) as e:
        lab_cell.hand.state()
    assert str(e.value) == message
    assert lab_cell.make_safe() == []
    for sid in (1, 2):
        s = dynamixel_bus.servos[sid]
        assert dynamixel_bus.wait_until(lambda s=s: s.goal_current == SAFE_LSB and s.goal_position == s.position)
    assert mg400_emulator.queue == [] and mg400_emulator.mode != 7 and "ResetRobot()" in mg400_emulator.log


def test_servo_timeout_is_a_device_error_then_safe_state(dynamixel_bus, mg400_emulator, lab_cell):
    dynamixel_bus.drop(1, 6)
    _fails_then_goes_safe(lab_cell, dynamixel_bus, mg400_emulator, DeviceTimeout,
                          "hand/left (Dynamixel id 1): sync read: no status packet after 6 tries "
                          "(check power, cable, id and baud rate)")


def test_corrupt_packets_are_a_device_error_then_safe_state(dynamixel_bus, mg400_emulator, lab_cell):
    dynamixel_bus.corrupt(2, 6)
    _fails_then_goes_safe(lab_cell, dynamixel_bus, mg400_emulator, DeviceFault,
                          "hand/right (Dynamixel id 2): sync read: corrupt status packet after 6 tries "
                          "(CRC or length mismatch: check the cable and termination)")


def test_overload_alert_names_servo_and_bit_then_safe_state_and_reboot(dynamixel_bus, mg400_emulator, lab_cell):
    lab_cell.hand.command({"left": 0.5, "right": 0.5})
    lab_cell.hand.flush()
    dynamixel_bus.step(3)
    dynamixel_bus.servos[1].alert(1 << 5)
    _fails_then_goes_safe(lab_cell, dynamixel_bus, mg400_emulator, DeviceFault,
                          "hand/left (Dynamixel id 1): hardware error alert: overload (bit 5); "
                          "torque is off until reboot")
    assert dynamixel_bus.servos[1].table[TORQUE_ENABLE] == 0 and dynamixel_bus.servos[2].table[TORQUE_ENABLE] == 1
    lab_cell.hand.reboot(("left",))
    assert dynamixel_bus.wait_until(lambda: dynamixel_bus.servos[1].table[TORQUE_ENABLE] == 1)
    assert dynamixel_bus.servos[1].table[HARDWARE_ERROR] == 0
    assert dynamixel_bus.servos[1].table[OPERATING_MODE] == 5
    assert lab_cell.hand.state().error is None


def test_the_sdk_stuffing_bug_is_fixed_in_our_packet_handler(dynamixel_bus, dynamixel_hand):
    # Data FF FF | FD FF FD FD: one stuffed FF FF FD followed by FF FD FD (docs/hardware.md §5)
    s = dynamixel_bus.servos[1]
    s.put(PRESENT_CURRENT, 2, 0xFFFF)
    s.table[PRESENT_POSITION:PRESENT_POSITION + 4] = bytes([0xFD, 0xFF, 0xFD, 0xFD])
    s.table[PRESENT_TEMPERATURE] = 41
    st = dynamixel_hand.state()
    assert st.fingers["left"].current_ma == pytest.approx(-2.69)
    assert st.fingers["left"].temperature_c == 41.0
    sdk = import_sdk()  # the unmodified SDK handler gets these bytes wrong
    gsr = sdk.GroupSyncRead(dynamixel_hand._port, sdk.PacketHandler(2.0), 224, 9)
    gsr.addParam(1)
    assert gsr.txRxPacket() == sdk.COMM_SUCCESS
    assert gsr.getData(1, 232, 1) != 41


def test_temperature_guard_refuses_to_close_a_hot_finger(dynamixel_bus, dynamixel_hand):
    dynamixel_bus.servos[2].table[PRESENT_TEMPERATURE] = 60
    st = dynamixel_hand.state()
    assert st.fingers["right"].error == ("temperature 60 C over the 52 C guard: not closing further until "
                                         "it cools")
    present = dynamixel_bus.servos[2].position
    dynamixel_hand.command({"left": 0.8, "right": 0.8})
    dynamixel_hand.flush()
    dynamixel_hand.state()
    assert dynamixel_bus.servos[2].goal_position == present and dynamixel_bus.servos[1].goal_position == 2498
    dynamixel_hand.command({"right": 0.0})
    dynamixel_hand.flush()
    assert dynamixel_bus.wait_until(lambda: dynamixel_bus.servos[2].goal_position == 205)  # opening is still allowed


def test_wrong_model_is_refused_at_setup():
    with DynamixelEmulator([Servo(1, model_number=30), Servo(2)]) as emu:
        with pytest.raises(DeviceFault) as e:
            DynamixelHand(hand_settings(emu.port)).connect()
    assert str(e.value) == ("hand/left (Dynamixel id 1): model number 30 (MX-28 (no current sensing: not "
                            "supported)) found, the cell config says XM430-W350 (1020)")


def test_a_missing_servo_is_named():
    # retries: a present servo's reply may come late on a busy machine (the SDK's packet timeout is
    # ~30 ms), which with none failed setup on servo 1 once; the missing one never answers
    with DynamixelEmulator([Servo(1)]) as emu:
        with pytest.raises(DeviceTimeout) as e:
            DynamixelHand(hand_settings(emu.port, retries=2)).connect()
    assert str(e.value).startswith("hand/right (Dynamixel id 2): ping: no status packet after 3 tries")


def test_relax_turns_torque_off_and_a_command_turns_it_on(dynamixel_bus, dynamixel_hand):
    dynamixel_hand.relax()
    assert dynamixel_bus.wait_until(lambda: dynamixel_bus.servos[1].table[TORQUE_ENABLE] == 0)
    dynamixel_hand.open()
    dynamixel_hand.flush()
    left = dynamixel_bus.servos[1]
    assert dynamixel_bus.wait_until(lambda: left.table[TORQUE_ENABLE] == 1 and left.goal_position == 205)


def test_set_current_limit_is_capped_by_the_configured_limit(dynamixel_bus, dynamixel_hand):
    dynamixel_hand.set_current_limit_ma(5000)
    assert dynamixel_bus.wait_until(lambda: dynamixel_bus.servos[1].goal_current == 1000 // 2.69)
    assert dynamixel_bus.servos[1].get(GOAL_POSITION, 4) == dynamixel_bus.servos[1].position
    assert dynamixel_bus.servos[1].get(GOAL_CURRENT, 2) <= dynamixel_bus.servos[1].get(CURRENT_LIMIT, 2)


def test_unknown_port_and_missing_sdk():
    with pytest.raises(ConnectionLost) as e:
        DynamixelHand(hand_settings("/dev/does-not-exist")).connect()
    assert str(e.value).startswith("hand (Dynamixel bus /dev/does-not-exist): cannot open the serial port")


class _LatePort:
    """The SDK port's timer and reads, scripted: `late` bytes arrive during the drain window."""

    def __init__(self, late: bytes, polls: int = 3):
        self.late, self.polls, self.cleared, self.window_ms = late, polls, 0, None

    def setPacketTimeoutMillis(self, ms):  # the SDK port's method names
        self.window_ms = ms

    def isPacketTimeout(self):
        self.polls -= 1
        return self.polls < 0

    def readPort(self, n):
        out, self.late = self.late[:n], self.late[n:]
        return out

    def clearPort(self):
        self.cleared += 1


def test_a_retried_transaction_drops_the_timed_out_trys_late_reply(dynamixel_bus, dynamixel_hand, caplog):
    # a reply that missed the SDK's timeout lands after the retry succeeded: left on the port, the
    # next transaction takes it for its own (a write's status read as a 1-byte register gave a fresh
    # clone's setup garbage alarm bits); the driver reads the bus dry for a while after any retry
    sdk = dynamixel_hand._sdk
    real_port, late = dynamixel_hand._port, packet(1, bytes([0x55, 0]))
    dynamixel_hand._port = fake = _LatePort(late)
    replies = iter([(sdk.COMM_RX_TIMEOUT, 0), (sdk.COMM_SUCCESS, 0)])
    try:
        assert dynamixel_hand._txrx("left", "write test", lambda: next(replies)) is None
    finally:
        dynamixel_hand._port = real_port
    assert fake.late == b"" and fake.cleared == 1 and fake.window_ms > 0
    assert "dropped 11 byte(s) of a late status packet after a retry" in caplog.text
    fake = _LatePort(late)
    dynamixel_hand._port = fake
    try:
        dynamixel_hand._txrx("left", "write test", lambda: (sdk.COMM_SUCCESS, 0))
    finally:
        dynamixel_hand._port = real_port
    assert fake.late == late and fake.cleared == 0, "no retry: nothing to drain"


def test_a_cap_before_connect_is_the_current_limit_register_from_torque_on(dynamixel_bus):
    hand = DynamixelHand(hand_settings(dynamixel_bus.port))
    hand.cap_current_ma(200.0)
    hand.connect()
    try:
        for s in dynamixel_bus.servos.values():
            assert dynamixel_bus.wait_until(lambda s=s: s.table[TORQUE_ENABLE] == 1)
            assert s.get(CURRENT_LIMIT, 2) == 200 // 2.69 and s.goal_current == 200 // 2.69
            assert max(s.held_currents()) == 200 // 2.69
        hand.set_current_limit_ma(900.0)
        assert dynamixel_bus.wait_until(lambda: dynamixel_bus.servos[2].goal_current == 200 // 2.69)
    finally:
        hand.close()


def test_a_cap_once_connected_lowers_the_goal_current_now(dynamixel_bus, dynamixel_hand):
    dynamixel_hand.cap_current_ma(120.0)
    servos = dynamixel_bus.servos.values()
    assert dynamixel_bus.wait_until(lambda: all(s.goal_current == 120 // 2.69 for s in servos))
    dynamixel_hand.cap_current_ma(250.0)  # above the present goal: nothing to lower
    dynamixel_hand.set_current_limit_ma(400.0)
    assert dynamixel_bus.wait_until(lambda: all(s.goal_current == 250 // 2.69 for s in servos))
