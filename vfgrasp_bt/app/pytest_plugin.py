"""pytest fixtures for testing stages, trees and drivers built on vfgrasp-bt (docs/testing.md).

Installed with the package (entry point `pytest11`), so any project's tests get them without a
conftest.py:

- `vfgrasp_blackboard` (autouse): the py_trees blackboard is global; it is cleared around every test.
- `mock_rig`, `mock_cell`: the deterministic mock cell (`drivers.mock`): time moves one frame
  period per camera read, every hand and arm command is recorded.
- `scripted_cell(frames, hand_fault=..., arm_fault=..., camera_timeout_at_s=...)`: a mock cell
  with scripted camera frames (a list, an iterator or `(index, t_s) -> Frame`) and device faults
  that fire at a cell time.
- `sim_cell(object=..., seed=...)`: the MuJoCo simulated cell with a catalogue item (closed after
  the test).
- `dynamixel_bus`, `dynamixel_hand`, `mg400_emulator`, `mg400_arm`, `realsense_recording`,
  `lab_cell`: the real-cell drivers against protocol-level emulators (two Dynamixel servos on a
  pseudo-terminal, an MG400 on loopback TCP, a librealsense recording).

`tick_until(tree, cell, predicate, max_ticks)` ticks a tree the way the runner does (sense and
perceive first, then the tree, then the cell's act step) until `predicate(tree)` holds.

Everything heavy (MuJoCo, the SDKs, the emulators) is imported inside its fixture, so loading the
plugin costs nothing in a test run that does not use it.
"""

from __future__ import annotations

import os
import weakref
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import py_trees
import pytest
from py_trees.common import Status

from vfgrasp_bt.core.types import Frame

if TYPE_CHECKING:
    from drivers.cell import Cell
    from drivers.dynamixel_hand import DynamixelHand
    from drivers.mg400 import MG400Arm
    from drivers.mock import FrameSource, MockRig
    from drivers.testing.dynamixel_emulator import DynamixelEmulator
    from drivers.testing.mg400_emulator import MG400Emulator


def pytest_configure(config: pytest.Config) -> None:
    # MuJoCo picks its renderer when imported: headless EGL unless the user chose one
    os.environ.setdefault("MUJOCO_GL", "egl")


# the blackboard --------------------------------------------------------------------------------
@pytest.fixture(autouse=True)
def vfgrasp_blackboard() -> Iterator[None]:
    """Clear the global py_trees blackboard (and its activity stream) before and after each test."""
    bb = py_trees.blackboard.Blackboard
    bb.enable_activity_stream(maximum_size=0)
    bb.clear()
    yield
    bb.clear()
    bb.disable_activity_stream()


# ticking -----------------------------------------------------------------------------------------
def finished(tree: py_trees.behaviour.Behaviour) -> bool:
    """The default `tick_until` predicate: the tree succeeded or failed."""
    return tree.status in (Status.SUCCESS, Status.FAILURE)


_ROOTS: weakref.WeakKeyDictionary[py_trees.behaviour.Behaviour, py_trees.composites.Sequence] = (
    weakref.WeakKeyDictionary())


def _rooted(tree: py_trees.behaviour.Behaviour, cell: Cell) -> py_trees.composites.Sequence:
    """The tree under a root like the runner's (sense, perceive, the tree), set up on `cell` once."""
    root = _ROOTS.get(tree)
    if root is None:
        from vfgrasp_bt.app.runner import implicit_children

        root = py_trees.composites.Sequence("root", memory=False, children=[*implicit_children(), tree])
        view = cell.for_behaviours()
        for node in root.iterate():
            node.setup(cell=view)
        cell.camera.start()
        _ROOTS[tree] = root
    return root


def tick_until(tree: py_trees.behaviour.Behaviour, cell: Cell,
               predicate: Callable[[py_trees.behaviour.Behaviour], bool] = finished, max_ticks: int = 600) -> int:
    """Tick `tree` on `cell` like the runner (sense, perceive, the tree; then the cell's act step)
    until `predicate(tree)` holds; returns the ticks taken. Fails the test when `max_ticks` pass
    first, naming the tree's status and the running node. Later calls continue the same tree."""
    root = _rooted(tree, cell)
    for n in range(1, max_ticks + 1):
        root.tick_once()
        cell.act()
        if predicate(tree):
            return n
    tip = tree.tip()
    where = f"; running: {tip.name} ({tip.feedback_message or 'no message'})" if tip is not None else ""
    raise AssertionError(f"{tree.name}: predicate not met within {max_ticks} ticks (status {tree.status.value}{where})")


# the mock cell -----------------------------------------------------------------------------------
@pytest.fixture
def mock_rig() -> MockRig:
    """The mock cell's devices (`drivers.mock.make_rig`): blank frames at 30 fps, 424x240."""
    from drivers.mock import make_rig

    return make_rig()


@pytest.fixture
def mock_cell(mock_rig: MockRig) -> Cell:
    """A mock cell on `mock_rig`; `mock_cell.hand.commands`, `mock_cell.arm.moves` record what was sent."""
    from drivers.mock import cell_from_rig

    return cell_from_rig(mock_rig)


def frame(color_bgr: np.ndarray, depth_mm: np.ndarray | float = 250.0, index: int = 0, t_s: float = 0.0) -> Frame:
    """A camera frame from a BGR image and a depth (mm: an array of the image's size or one value),
    with the D405's intrinsics scaled to the image size."""
    from drivers.mock import d405_intrinsics

    h, w = color_bgr.shape[:2]
    depth = np.broadcast_to(np.asarray(depth_mm, dtype=np.float64), (h, w))
    depth_scale_m = 1e-4
    raw = np.round(depth / 1000.0 / depth_scale_m).astype(np.uint16)
    return Frame(np.ascontiguousarray(color_bgr, dtype=np.uint8), raw, depth_scale_m, d405_intrinsics(w, h), t_s, index)


ScriptedCell = Callable[..., "Cell"]


@pytest.fixture
def scripted_cell() -> ScriptedCell:
    """`scripted_cell(frames=None, *, fps=30.0, width=424, height=240, hand_fault=None,
    arm_fault=None, camera_timeout_at_s=None, config=None)`: a mock cell whose camera plays
    `frames` (a list or iterator of `Frame`, or `(index, t_s) -> Frame`; None: blank frames) and
    whose hand / arm raise `DeviceFault(message)` from `(at_s, message)` on, and whose camera times
    out from `camera_timeout_at_s` on. `config` is a mock cell config (e.g. its `safe_state`)."""
    from drivers.mock import Fault, cell_from_rig, make_rig
    from vfgrasp_bt.core.errors import DeviceFault

    def make(frames: Iterable[Frame] | FrameSource | None = None, *, fps: float = 30.0, width: int = 424,
             height: int = 240, hand_fault: tuple[float, str] | None = None,
             arm_fault: tuple[float, str] | None = None, camera_timeout_at_s: float | None = None,
             config: dict[str, Any] | None = None) -> Cell:
        rig = make_rig(frames, fps=fps, width=width, height=height)
        if hand_fault is not None:
            rig.hand.fault = Fault(hand_fault[0], DeviceFault("hand", hand_fault[1]))
        if arm_fault is not None:
            rig.arm.fault = Fault(arm_fault[0], DeviceFault("arm", arm_fault[1]))
        rig.camera.timeout_at_s = camera_timeout_at_s
        return cell_from_rig(rig, config=config)

    return make


# the simulated cell ------------------------------------------------------------------------------
SimCellFactory = Callable[..., "Cell"]


@pytest.fixture
def sim_cell() -> Iterator[SimCellFactory]:
    """`sim_cell(object="sausage", seed=0, cell="sim", **config)`: the MuJoCo cell from a cell
    config (a name under drivers/cells/ or a path; keys in `config` override it) with a catalogue
    item (or an object YAML path) placed by `seed`. Bit-deterministic; closed after the test."""
    from drivers.cell import load_cell_config
    from drivers.sim.cell import make_sim_cell

    made: list[Cell] = []

    def make(object: str = "sausage", seed: int = 0, cell: str = "sim", **config: Any) -> Cell:  # noqa: A002
        cfg = load_cell_config(cell)
        cfg.update(config)
        c = make_sim_cell(cfg, object=object, seed=seed)
        made.append(c)
        return c

    yield make
    for c in made:
        c.close()


# the real-cell drivers on protocol emulators -----------------------------------------------------
@pytest.fixture
def dynamixel_bus() -> Iterator[DynamixelEmulator]:
    """Two emulated Dynamixel XM servos (ids 1 and 2, Protocol 2.0) on a pseudo-terminal: `.port`."""
    from drivers.testing.dynamixel_emulator import DynamixelEmulator, Servo

    with DynamixelEmulator([Servo(1), Servo(2)]) as emu:
        yield emu


@pytest.fixture
def dynamixel_hand(dynamixel_bus: DynamixelEmulator) -> Iterator[DynamixelHand]:
    """The T-42 driver (dynamixel-sdk) connected to `dynamixel_bus`."""
    from drivers.dynamixel_hand import DynamixelHand
    from drivers.testing.settings import hand_settings

    h = DynamixelHand(hand_settings(dynamixel_bus.port))
    h.connect()
    yield h
    h.close()


@pytest.fixture
def mg400_emulator() -> Iterator[MG400Emulator]:
    """An MG400 controller on loopback TCP (dashboard, motion and feedback ports: `.ports`)."""
    from drivers.testing.mg400_emulator import MG400Emulator

    with MG400Emulator() as emu:
        yield emu


@pytest.fixture
def mg400_arm(mg400_emulator: MG400Emulator) -> Iterator[MG400Arm]:
    """The MG400 driver connected to `mg400_emulator`."""
    from drivers.mg400 import MG400Arm
    from drivers.testing.settings import arm_settings

    a = MG400Arm(arm_settings(mg400_emulator))
    a.connect()
    yield a
    a.close()


@pytest.fixture(scope="session")
def realsense_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A synthetic librealsense recording (.db3) the playback camera plays (made once per session)."""
    from drivers.testing.realsense_recording import record_synthetic

    return record_synthetic(tmp_path_factory.mktemp("rs") / "synthetic.db3")


@pytest.fixture
def lab_cell(dynamixel_bus: DynamixelEmulator, mg400_emulator: MG400Emulator, realsense_recording: Path,
             tmp_path: Path) -> Iterator[Cell]:
    """The hardware cell (`kind: hardware`) on the emulators, the camera playing `realsense_recording`;
    connected, closed after the test."""
    from drivers.cell import load_cell_config, make_cell
    from drivers.testing.settings import lab_config_text

    path = tmp_path / "emulated.yaml"
    path.write_text(lab_config_text(dynamixel_bus, mg400_emulator, realsense_recording))
    c = make_cell(load_cell_config(path))
    c.connect()
    yield c
    c.close()
