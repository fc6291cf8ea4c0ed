"""A bench for stage tests: a mock rig whose camera renders the synthetic eye-in-hand world, and a
root like the runner's (sense, perceive, then the stages under test), ticked in lockstep."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import py_trees
import pytest
from py_trees.common import Status

from behaviours.base import VfBehaviour
from behaviours.perceive import Perceive
from behaviours.sense import Sense
from drivers.cell import Cell
from drivers.mock import MockRig, cell_from_rig, make_rig
from drivers.mock_scene import MockObject, SyntheticWorld, attach_synthetic_scene


@dataclass
class Bench:
    rig: MockRig
    world: SyntheticWorld
    cell: Cell
    root: py_trees.composites.Sequence
    ticks: int = 0

    def tick(self, n: int = 1) -> Status:
        for _ in range(n):
            self.root.tick_once()
            self.cell.act()
            self.ticks += 1
        return self.root.status

    def run(self, max_ticks: int = 600) -> Status:
        """Tick until the stages finish (or `max_ticks`); returns the stages' status."""
        stages = self.root.children[-1]
        for _ in range(max_ticks):
            self.tick()
            if stages.status in (Status.SUCCESS, Status.FAILURE):
                break
        return stages.status

    def events(self, kind: str | None = None) -> list:
        out = []
        for node in self.root.iterate():
            if isinstance(node, VfBehaviour):
                out += [e for e in node.events if kind is None or e.kind == kind]
        return out


def make_bench(stages: Sequence[py_trees.behaviour.Behaviour] | py_trees.behaviour.Behaviour,
               obj: MockObject | None = None, seed: int = 0) -> Bench:
    rig = make_rig()
    world = attach_synthetic_scene(rig, obj, seed)
    cell = cell_from_rig(rig)
    if isinstance(stages, py_trees.behaviour.Behaviour):
        tree = stages
    else:
        tree = py_trees.composites.Sequence("stages", memory=True, children=list(stages))
    root = py_trees.composites.Sequence("root", memory=False, children=[Sense(name="sense"),
                                                                       Perceive(name="perceive"), tree])
    for node in root.iterate():
        node.setup(cell=cell)
    rig.camera.start()
    return Bench(rig, world, cell, root)


@pytest.fixture
def bench_factory():
    return make_bench
