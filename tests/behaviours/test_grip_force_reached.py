"""grip_force_reached on the mock hand with the 1-D elastic object of force_world."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from behaviours.grip_force_reached import GripForceReached
from drivers.mock import cell_from_rig, make_rig
from tests.behaviours.force_world import squeeze_cell
from tests.behaviours.rooted import behind_sense

BB = py_trees.blackboard.Blackboard


def make(**params):
    cell, rig, world = squeeze_cell(k_n_per_mm=0.5)
    node = GripForceReached(name="reached", **params)
    root = behind_sense(cell, node)
    return root, node, rig, world


def close_to(rig, world, compression_mm):
    c = world.contact_closure() + compression_mm / 2 / world.travel_mm_per_closure
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = c


def test_runs_below_the_force_and_succeeds_at_it():
    root, node, rig, world = make(force_n=1.0)
    close_to(rig, world, 1.0)  # 0.5 N
    root.tick_once()
    assert node.status == Status.RUNNING
    close_to(rig, world, 2.2)  # 1.1 N
    root.tick_once()
    assert node.status == Status.SUCCESS
    (ev,) = [e for e in node.events if e.kind == "grip_force_reached"]
    assert ev.values["grip_n"] == pytest.approx(1.1)


def test_max_counts_the_larger_finger_and_mean_both():
    root, node, rig, world = make(force_n=1.0, grip_force="mean")
    close_to(rig, world, 2.2)
    read = world.read
    world.read = lambda: {**read(), "left": 0.0}  # the left finger touches the item off its pad
    root.tick_once()
    assert node.status == Status.RUNNING  # mean 0.55 N
    root2, node2, rig2, world2 = make(force_n=1.0, grip_force="max")
    close_to(rig2, world2, 2.2)
    read2 = world2.read
    world2.read = lambda: {**read2(), "left": 0.0}
    root2.tick_once()
    assert node2.status == Status.SUCCESS


def test_frames_in_a_row():
    root, node, rig, world = make(force_n=1.0, frames=3)
    close_to(rig, world, 2.2)
    root.tick_once()
    root.tick_once()
    assert node.status == Status.RUNNING
    close_to(rig, world, 1.0)
    root.tick_once()
    close_to(rig, world, 2.2)
    root.tick_once()
    root.tick_once()
    assert node.status == Status.RUNNING
    root.tick_once()
    assert node.status == Status.SUCCESS


def test_fails_without_a_force_source():
    rig = make_rig()
    rig.force = None  # type: ignore[assignment]
    cell = cell_from_rig(rig)
    node = GripForceReached(name="reached")
    root = behind_sense(cell, node)
    root.tick_once()
    assert node.status == Status.FAILURE
    assert "no force source" in node.feedback_message
