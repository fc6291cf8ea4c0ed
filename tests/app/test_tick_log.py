"""tick_log: the /blackboard message holds every declared key with a value; a frozen value's JSON is
reused while the key keeps the same object, a mutable value is written afresh."""

from __future__ import annotations

import json

import py_trees

from vfgrasp_bt.app.record import to_jsonable
from vfgrasp_bt.app.tick_log import TickLog, immutable, preorder
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.keys import Key, register_key
from vfgrasp_bt.core.types import PerFinger, Pose


def test_values_frozen_ones_reused_mutable_ones_rewritten():
    register_key(Key("/test/mutable", "dict", "a plugin's mutable value"))
    try:
        log = TickLog.__new__(TickLog)
        log._json = {}
        bb = py_trees.blackboard.Blackboard
        pose = Pose(1.0, 2.0, 3.0)
        bb.set(K.GRASP_APPROACH, pose)
        bb.set(K.FORCE_TARGET, PerFinger(left=1.0, right=2.0))
        bb.set(K.ITEM_DROPPED, None)
        box = {"n": 1}
        bb.set("/test/mutable", box)
        first = json.loads(log.blackboard(3, 0.1))
        assert first["tick"] == 3 and first["cell_time_s"] == 0.1
        assert first["values"] == {K.GRASP_APPROACH: to_jsonable(pose), K.FORCE_TARGET: {"left": 1.0, "right": 2.0},
                                   K.ITEM_DROPPED: None, "/test/mutable": {"n": 1}}
        assert log._json[K.GRASP_APPROACH][0] is pose and "/test/mutable" not in log._json
        box["n"] = 2
        assert json.loads(log.blackboard(4, 0.2))["values"]["/test/mutable"] == {"n": 2}
    finally:
        K.SCHEMA.pop("/test/mutable")


def test_immutable_values():
    assert immutable(Pose(0, 0, 0)) and immutable((1, "a", PerFinger(left=1.0))) and immutable(None)
    assert not immutable({"a": 1}) and not immutable([1]) and not immutable((1, [2]))


def test_preorder_lists_a_node_before_its_children():
    a, b = py_trees.behaviours.Success("a"), py_trees.behaviours.Success("b")
    root = py_trees.composites.Sequence("root", memory=True, children=[
        py_trees.composites.Selector("sel", memory=False, children=[a]), b])
    assert [n.name for n in preorder(root)] == ["root", "sel", "a", "b"]
