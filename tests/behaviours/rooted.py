"""Stages under a root like the runner's for the behaviour tests: `sense` first, then the stages in
turn, each set up on the cell (perceive is left out: these rigs script what perception would see).
Or a stage set up alone, for what it does without a frame or before one."""

from __future__ import annotations

import py_trees

from behaviours.sense import Sense
from drivers.mock import MockRig, cell_from_rig, make_rig


def behind_sense(cell, *stages: py_trees.behaviour.Behaviour,
                 start_camera: bool = True) -> py_trees.composites.Sequence:
    root = py_trees.composites.Sequence("root", memory=False, children=[Sense(name="sense"), *stages])
    for node in root.iterate():
        node.setup(cell=cell)
    if start_camera:
        cell.camera.start()
    return root


def set_up_alone(stage: py_trees.behaviour.Behaviour) -> MockRig:
    """`stage` set up on its own, no `sense` before it, on a new mock rig's cell as the runner hands
    it to behaviours; returns the rig (its clock is the stage's)."""
    rig = make_rig()
    stage.setup(cell=cell_from_rig(rig).for_behaviours())
    return rig
