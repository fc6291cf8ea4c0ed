"""The force servo's test rig: `force_hold` behind `sense` on the mock hand squeezing a 1-D elastic
object (tests/behaviours/force_world.py), and a tick loop that records the pad forces."""

from __future__ import annotations

import py_trees
from py_trees.common import Status

from behaviours.force_hold import ForceHold
from tests.behaviours.force_world import squeeze_cell
from tests.behaviours.rooted import behind_sense
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.force_servo import ServoState
from vfgrasp_bt.core.types import PerFinger

BB = py_trees.blackboard.Blackboard


def make(k=0.5, stiffness_value=None, **params):
    cell, rig, world = squeeze_cell(k_n_per_mm=k)
    c0 = world.contact_closure()
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = c0
    BB.set(K.CONTACT_CLOSURE, dict.fromkeys(rig.hand.fingers, c0))
    if stiffness_value is not None:
        BB.set(K.STIFFNESS, stiffness_value)
    params.setdefault("servo_n_per_closure", 1e4)  # the mock hand itself is rigid
    hold = ForceHold(name="hold", **params)
    root = behind_sense(cell, hold)
    return root, hold, rig, world


def servo_state(time_s, target_n, closure):
    """A force servo's state as `force_hold` leaves it, holding `target_n` at `closure` per finger."""
    fingers = ("left", "right")
    return ServoState(time_s, True, True, target_n, PerFinger(dict.fromkeys(fingers, 0.0)),
                      PerFinger(dict.fromkeys(fingers, closure)), 25.0)


def tick(root, cell_rig, n):
    trace = []
    for _ in range(n):
        root.tick_once()
        cell_rig.hand.flush()
        trace.append((cell_rig.clock.now(), dict(BB.get(K.FORCE_N) or {})))
        if root.children[-1].status != Status.RUNNING:
            break
    return trace
