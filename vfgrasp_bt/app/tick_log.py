"""What the runner logs each control cycle: driver states, closures, forces, transforms, the grasp
indices and guards, every node's status and the whole declared blackboard (channels.py)."""

from __future__ import annotations

import dataclasses
import enum
import json
from collections.abc import Iterator
from typing import Any

import py_trees

from vfgrasp_bt.app import channels as ch
from vfgrasp_bt.app.record import RunRecord, dumps, to_jsonable
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.camera_mount import CameraInHand
from vfgrasp_bt.core.types import PerFinger


def _get(key: str) -> Any:
    try:
        return py_trees.blackboard.Blackboard.get(key)
    except KeyError:
        return None


def node_tag(node: py_trees.behaviour.Behaviour) -> str:
    """A node's behaviour tag, or its py_trees class for composites and decorators."""
    return str(getattr(node, "tag", "") or type(node).__name__.lower())


def preorder(node: py_trees.behaviour.Behaviour) -> Iterator[py_trees.behaviour.Behaviour]:
    """A node, then its children's subtrees in order (the order a recipe reads)."""
    yield node
    for child in node.children:
        yield from preorder(child)


def tree_status(root: py_trees.behaviour.Behaviour, tree: py_trees.behaviour.Behaviour) -> dict[str, Any]:
    tip = tree.tip()
    return {"status": tree.status.name, "tip": tip.name if tip is not None else "",
            "nodes": [{"path": n.name, "tag": node_tag(n), "status": n.status.name, "feedback": n.feedback_message}
                      for n in preorder(root)]}


def immutable(value: Any) -> bool:
    """Whether a value cannot change in place (so its JSON can be reused while it is the same object)."""
    if isinstance(value, (str, int, float, bool, enum.Enum, PerFinger, type(None))):
        return True
    if isinstance(value, tuple):
        return all(immutable(v) for v in value)
    return dataclasses.is_dataclass(value) and not isinstance(value, type) and value.__dataclass_params__.frozen


class TickLog:
    """Publishes one cycle's messages to a run record."""

    def __init__(self, record: RunRecord, root: py_trees.behaviour.Behaviour, tree: py_trees.behaviour.Behaviour,
                 hand: Any, mount: CameraInHand | None, travel_mm_per_closure: float):
        self.record, self.root, self.tree, self.hand = record, root, tree, hand
        self.mount, self.travel = mount, travel_mm_per_closure
        self._json: dict[str, tuple[Any, str]] = {}  # key -> (its last value, that value's JSON)

    def _value_json(self, key: str, value: Any) -> str:
        """A blackboard value as JSON; most keys keep their value for many cycles (the background,
        the colour model, settings), and a frozen value's JSON is written once."""
        cached = self._json.get(key)
        if cached is not None and cached[0] is value:
            return cached[1]
        text = json.dumps(to_jsonable(value), separators=(",", ":"))
        if immutable(value):
            self._json[key] = (value, text)
        return text

    def blackboard(self, tick: int, now_s: float) -> bytes:
        """The /blackboard message: every declared key that has a value (None included)."""
        storage = py_trees.blackboard.Blackboard.storage
        values = ",".join(f"{json.dumps(k)}:{self._value_json(k, storage[k])}" for k in K.SCHEMA if k in storage)
        head = json.dumps({"tick": tick, "cell_time_s": to_jsonable(now_s)}, separators=(",", ":"))
        return f'{head[:-1]},"values":{{{values}}}}}'.encode()

    def log(self, tick: int, now_s: float, cycle: dict[str, Any] | None) -> None:
        """This cycle's messages, written together (the frame's images follow from the encoder)."""
        r = self.record
        ns = r.stamp_ns(now_s)
        head = {"tick": tick, "cell_time_s": now_s}
        out: list[tuple[str, int, bytes]] = []

        def add(topic: str, payload: dict[str, Any]) -> None:
            out.append((topic, ns, dumps(payload)))

        frame, hand, arm = _get(K.CAMERA_FRAME), _get(K.HAND_STATE), _get(K.ARM_STATE)
        if frame is not None:
            arrived = _get(K.CLOCK_S)  # the cell clock when sense had the frame
            arrived = now_s if arrived is None else arrived
            r.frame(frame, tick, arrived)
            obs = _get(K.OBSERVATION)
            if obs is not None and r.frames_every and frame.index % r.frames_every == 0:
                frame_ns = r.stamp_ns(arrived)
                out.append(("/camera/annotations", frame_ns, ch.annotations(frame_ns, obs)))
        closure = None
        if hand is not None:
            add("/hand/state", {**head, **to_jsonable(hand)})
            closure = {f: st.closure for f, st in hand.fingers.items()}
            add("/hand/closure", {**head, "measured": closure, "commanded": self.hand.commanded})
        if arm is not None:
            add("/arm/state", {**head, **to_jsonable(arm)})
        out.append(("/tf", ns, ch.transforms(ns, arm.pose if arm is not None else None, self.mount, closure,
                                             self.travel)))
        measured, target = _get(K.FORCE_N), _get(K.FORCE_TARGET)
        if measured is not None or target is not None:
            add("/force", {**head, "measured_n": measured, "target_n": target})
        ifg = _get(K.IFG)
        if ifg is not None:
            add("/grasp/ifg", {**head, **to_jsonable(ifg)})
        guards = {"detections": _get(K.GUARD_EVENTS), "item_dropped": _get(K.ITEM_DROPPED) or None,
                  "item_rise_mm": _get(K.ITEM_RISE_MM)}
        if any(v is not None for v in guards.values()):
            add("/guards", {**head, **guards})
        add("/tree", {**head, **tree_status(self.root, self.tree)})
        out.append(("/blackboard", ns, self.blackboard(tick, now_s)))
        if cycle is not None:
            add("/runner/cycle", {**head, **{f"{s}_ms": v for s, v in cycle.items() if s != "overrun"},
                                  "overrun": cycle["overrun"]})
        r.publisher.publish_many(out)
