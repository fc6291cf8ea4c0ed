"""Helpers for the simulated-cell tests: build a cell, lower the hand, grasp through the Hand
interface only (the way a behaviour would: step the target, detect the stall, squeeze)."""

from __future__ import annotations

import pytest

from drivers.cell import Cell, load_cell_config
from drivers.sim.cell import make_sim_cell
from vfgrasp_bt.core.types import Pose


@pytest.fixture
def sim_config():
    return load_cell_config("sim")


def new_cell(obj: str | object = "sausage", seed: int = 0, **overrides) -> Cell:
    config = load_cell_config("sim")
    config.update(overrides)
    cell = make_sim_cell(config, object=obj, seed=seed)
    cell.camera.start()
    return cell


def run_frames(cell: Cell, n: int) -> None:
    for _ in range(n):
        cell.camera.read(1.0)
        cell.act()


def move(cell: Cell, pose: Pose, speed_mm_s: float = 200.0, accel_mm_s2: float | None = None,
         max_frames: int = 300) -> None:
    m = cell.arm.move_to(pose, speed_mm_s, accel_mm_s2)
    for _ in range(max_frames):
        if m.done():
            break
        run_frames(cell, 1)
    assert m.done() and m.error is None, m.error


def lower_and_feed(cell: Cell, z_mm: float | None = None) -> None:
    spec = cell.truth.world.spec
    here = cell.arm.pose()
    z = z_mm if z_mm is not None else max(20.0, spec.height_mm / 2)
    move(cell, Pose(here.x_mm, here.y_mm, z, here.r_deg))
    cell.feeder.request_object()
    run_frames(cell, 5)


def close_until_stall(cell: Cell, current_ma: float, step: float = 0.02,
                      max_frames: int = 90) -> dict[str, float]:
    """Step the closure target until both fingers lag it (blocked); returns the contact closures."""
    hand = cell.hand
    hand.set_current_limit_ma(current_ma)
    target = 0.0
    for _ in range(max_frames):
        target = min(1.0, target + step)
        hand.command({f: target for f in hand.fingers})
        run_frames(cell, 1)
        s = hand.state()
        if all(target - s.closure(f) > 0.05 for f in hand.fingers):
            break
    s = hand.state()
    return {f: s.closure(f) for f in hand.fingers}


def squeeze(cell: Cell, contact: dict[str, float], extra: float, frames: int = 20) -> dict[str, float]:
    cell.hand.command({f: min(1.0, c + extra) for f, c in contact.items()})
    run_frames(cell, frames)
    s = cell.hand.state()
    return {f: s.closure(f) for f in cell.hand.fingers}
