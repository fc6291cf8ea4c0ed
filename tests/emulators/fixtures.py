"""pytest fixtures around the emulators: a test module loads them with
`pytest_plugins = ["tests.emulators.fixtures"]`."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from drivers.dynamixel_hand import DynamixelHand
from drivers.mg400 import MG400Arm
from drivers.testing.dynamixel_emulator import DynamixelEmulator, Servo
from drivers.testing.mg400_emulator import MG400Emulator
from drivers.testing.realsense_recording import record_synthetic
from drivers.testing.settings import arm_settings, hand_settings, lab_config_text


@pytest.fixture
def bus() -> Iterator[DynamixelEmulator]:
    with DynamixelEmulator([Servo(1), Servo(2)]) as emu:
        yield emu


@pytest.fixture
def hand(bus: DynamixelEmulator) -> Iterator[DynamixelHand]:
    h = DynamixelHand(hand_settings(bus.port))
    h.connect()
    yield h
    h.close()


@pytest.fixture
def robot() -> Iterator[MG400Emulator]:
    with MG400Emulator() as emu:
        yield emu


@pytest.fixture
def arm(robot: MG400Emulator) -> Iterator[MG400Arm]:
    a = MG400Arm(arm_settings(robot))
    a.connect()
    yield a
    a.close()


@pytest.fixture(scope="session")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return record_synthetic(tmp_path_factory.mktemp("rs") / "synthetic.db3")


@pytest.fixture
def cell(bus: DynamixelEmulator, robot: MG400Emulator, recording: Path, tmp_path: Path):
    """A hardware cell on the emulators (camera: the synthetic recording), connected."""
    from drivers.cell import load_cell_config, make_cell

    path = tmp_path / "emulated.yaml"
    path.write_text(lab_config_text(bus, robot, recording))
    c = make_cell(load_cell_config(path))
    c.connect()
    yield c
    c.close()
