"""Stages under a root like the runner's for the behaviour tests: `sense` first, then the stages in
turn, each set up on the cell (perceive is left out: these rigs script what perception would see)."""

from __future__ import annotations

import py_trees

from behaviours.sense import Sense


def behind_sense(cell, *stages: py_trees.behaviour.Behaviour,
                 start_camera: bool = True) -> py_trees.composites.Sequence:
    root = py_trees.composites.Sequence("root", memory=False, children=[Sense(name="sense"), *stages])
    for node in root.iterate():
        node.setup(cell=cell)
    if start_camera:
        cell.camera.start()
    return root
