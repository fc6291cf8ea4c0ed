"""JSON schemas of the run log's JSON channels: hand-written for the typed channels (fields with
titles, types and units), generated from the key types for the blackboard.

Foxglove reads a channel's JSON schema to offer its fields in plots and message paths; a reader
that has never seen this package learns from it what each number is and in which unit.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import types
import typing
from collections.abc import Mapping
from typing import Any

import numpy as np

from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.types import FINGERS, Frame, PerFinger

NULLABLE = "null"


def number(desc: str, nullable: bool = False) -> dict[str, Any]:
    return {"type": ["number", NULLABLE] if nullable else "number", "description": desc}


def text(desc: str, nullable: bool = False) -> dict[str, Any]:
    return {"type": ["string", NULLABLE] if nullable else "string", "description": desc}


def per_finger(desc: str, unit: str, nullable: bool = False) -> dict[str, Any]:
    return {"type": ["object", NULLABLE] if nullable else "object", "description": f"{desc}, per finger",
            "properties": {f: number(f"{f} finger ({unit})") for f in FINGERS}}


def channel_schema(title: str, description: str, properties: dict[str, Any]) -> dict[str, Any]:
    """A channel's message: the cycle it belongs to, the cell time, then its own fields."""
    return {"title": title, "description": description, "type": "object",
            "properties": {"tick": {"type": "integer", "description": "control cycle (1 = the first)"},
                           "cell_time_s": number("cell clock at this cycle (s)"), **properties}}


FINGER_STATE = {"type": "object", "properties": {
    "closure": number("closure (0 open .. 1 closed)"),
    "current_ma": number("motor current (mA)"),
    "moving": {"type": "boolean", "description": "the servo is still moving"},
    "error": text("the servo's error, null when none", nullable=True),
    "temperature_c": number("servo temperature (degC), null when not read", nullable=True)}}

POSE = {"type": "object", "description": "tool pose in the arm's base frame", "properties": {
    "x_mm": number("x (mm)"), "y_mm": number("y (mm)"), "z_mm": number("z (mm)"),
    "r_deg": number("rotation about z (deg)")}}

STEPS = ("read", "perceive", "tick", "act", "total")
STEP_DOCS = {"read": "rest of sense after the camera frame arrived: hand, arm and force states",
             "perceive": "perception (segmentation, contact)", "tick": "the recipe tree",
             "act": "flushing the hand and arm commands", "total": "frame arrival to commands flushed"}

JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    "/camera/frame": channel_schema("vfgrasp.CameraFrame", "a recorded camera frame: the facts a replay needs", {
        "index": {"type": "integer", "description": "the camera's frame number"},
        "timestamp_s": number("the camera's own capture time (s; the simulated camera's is cell time)"),
        "depth_scale_m": number("metres per depth unit of /camera/depth/raw (m)"),
        "width": {"type": "integer", "description": "image width (px)"},
        "height": {"type": "integer", "description": "image height (px)"},
        "fx": number("focal length x (px)"), "fy": number("focal length y (px)"),
        "ppx": number("principal point x (px)"), "ppy": number("principal point y (px)"),
        "coeffs": {"type": "array", "items": {"type": "number"},
                   "description": "distortion coefficients (Brown-Conrady k1 k2 p1 p2 k3)"}}),
    "/hand/state": channel_schema("vfgrasp.HandState", "the hand as read this cycle", {
        "timestamp_s": number("when the hand driver read it (cell clock, s)"),
        "fingers": {"type": "object", "description": "per finger",
                    "properties": {f: {**FINGER_STATE, "description": f"{f} finger"} for f in FINGERS}}}),
    "/hand/closure": channel_schema("vfgrasp.Closures", "finger closures: measured and last commanded", {
        "measured": per_finger("measured closure", "0 open .. 1 closed"),
        "commanded": per_finger("last command after the limits (null after hold / open / relax)",
                                "0 open .. 1 closed", nullable=True)}),
    "/arm/state": channel_schema("vfgrasp.ArmState", "the arm as read this cycle", {
        "pose": POSE, "mode": {"type": "string", "enum": ["disabled", "idle", "moving", "error"],
                               "description": "controller mode"},
        "error": text("the controller's error, null when none", nullable=True),
        "timestamp_s": number("when the arm driver read it (cell clock, s)")}),
    "/force": channel_schema("vfgrasp.Forces", "contact force per finger: measured and the servo's target", {
        "measured_n": per_finger("measured contact force", "N", nullable=True),
        "target_n": per_finger("force-servo target (null before the servo runs)", "N", nullable=True)}),
    "/grasp/ifg": channel_schema("vfgrasp.IfG", "the grasp indices IfG1-4 during the squeeze", {
        "ifg1": number("hand centroid shift per frame (px^2)", nullable=True),
        "ifg2": number("object centroid shift since the squeeze began (px)", nullable=True),
        "ifg3": number("mean 3D displacement of object points per frame (mm)", nullable=True),
        "ifg4": number("hand area hidden by the object, share of the object's area (1)", nullable=True),
        "satisfied": {"type": "array", "items": {"type": "boolean"},
                      "description": "which of ifg1..ifg4 is past its threshold"},
        "fired": text("the first satisfied index, null while the squeeze goes on", nullable=True),
        "thresholds": {"type": "object", "description": "the recipe's thresholds", "properties": {
            "ifg1": number("(px^2)"), "ifg2": number("(px)"), "ifg3": number("(mm)"), "ifg4": number("(1)")}},
        "frames": {"type": "integer", "description": "frames since the squeeze began"},
        "tracked_points": {"type": "integer", "description": "object points tracked for IfG3"}}),
    "/guards": channel_schema("vfgrasp.Guards", "the carry guards: detections so far and the item's state", {
        "detections": {"type": "array", "description": "drop / rotation guard detections during the carry",
                       "items": {"type": "object", "properties": {
                           "kind": text("drop or rotation"), "time_s": number("cell time (s)"),
                           "value": number("the change read (px for drop, deg for rotation)"),
                           "threshold": number("its threshold (px or deg)"),
                           "leg": {"type": "integer", "description": "leg of the lift path"},
                           "stage": text("the stage watching")}}},
        "item_dropped": text("why the item was seen leaving the hand, null when not", nullable=True),
        "item_rise_mm": number("how far the item's top rose above the table (mm)", nullable=True)}),
    "/tree": channel_schema("vfgrasp.TreeStatus", "every node's status after this tick", {
        "status": {"type": "string", "enum": ["RUNNING", "SUCCESS", "FAILURE", "INVALID"],
                   "description": "the recipe tree's status"},
        "tip": text("the deepest running node's path"),
        "nodes": {"type": "array", "description": "every node, each before its children", "items": {
            "type": "object", "properties": {
                "path": text("node path (the recipe's structure)"), "tag": text("behaviour tag or composite kind"),
                "status": text("RUNNING, SUCCESS, FAILURE or INVALID"),
                "feedback": text("the node's feedback message")}}}}),
    "/runner/cycle": channel_schema("vfgrasp.Cycle", "this cycle's timing, from the frame's arrival (the camera "
                                                     "read returning) to the commands being flushed", {
        **{f"{s}_ms": number(f"{STEP_DOCS[s]} (ms)") for s in STEPS},
        "overrun": {"type": "boolean", "description": "total took longer than the camera period"}}),
}


def blackboard_schema() -> dict[str, Any]:
    """The /blackboard channel: every key of the schema (plugin keys included) with its doc."""
    values = {}
    for key in sorted(K.SCHEMA.values(), key=lambda k: k.path):
        try:
            tp: Any = key.resolve_type()
        except (ImportError, AttributeError, KeyError):
            tp = Any
        values[key.path] = {**type_schema(tp), "description": f"{key.doc} [{key.type}]"}
    return channel_schema("vfgrasp.Blackboard", "every declared blackboard key that has a value this cycle", {
        "values": {"type": "object", "description": "by key path; a key without a value is absent",
                   "properties": values}})


def type_schema(tp: Any, depth: int = 0) -> dict[str, Any]:
    """The JSON schema of `record.to_jsonable(value)` for a value of type `tp`."""
    if depth > 4 or tp is Any:
        return {"description": "any JSON value"}
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        return {"anyOf": [type_schema(a, depth + 1) for a in typing.get_args(tp)]}
    if tp is type(None):
        return {"type": "null"}
    if tp is bool:
        return {"type": "boolean"}
    if tp is int:
        return {"type": "integer"}
    if tp is float:
        return {"type": ["number", "null"]}  # non-finite values are written as null
    if tp is str:
        return {"type": "string"}
    if tp is Frame:
        return {"type": "object", "title": "Frame", "description": "a camera frame, summarised (the images are "
                "on /camera/*)", "properties": {"index": {"type": "integer"}, "timestamp_s": number("(s)"),
                                                "shape": {"type": "array", "items": {"type": "integer"}}}}
    if tp is PerFinger:
        return {"type": "object", "title": "PerFinger", "properties": {f: {"type": "number"} for f in FINGERS}}
    if tp is np.ndarray:
        return {"type": ["array", "object"], "description": "up to 16 values as lists, a larger array as "
                                                            "{array: shape, dtype}"}
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        return {"type": "string", "enum": [str(m.value) for m in tp]}
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        try:
            hints = typing.get_type_hints(tp)
        except (NameError, TypeError):
            hints = {}
        props = {}
        for f in dataclasses.fields(tp):
            prop = {"title": f.name, **type_schema(hints.get(f.name, Any), depth + 1)}
            doc, unit = f.metadata.get("doc"), f.metadata.get("unit")
            if doc or unit:
                prop["description"] = f"{doc or f.name}{f' ({unit})' if unit else ''}"
            props[f.name] = prop
        return {"type": "object", "title": tp.__name__, "properties": props}
    if origin is not None and isinstance(origin, type) and issubclass(origin, Mapping):
        args = typing.get_args(tp)
        return {"type": "object", "additionalProperties": type_schema(args[1], depth + 1) if len(args) == 2 else {}}
    if origin in (tuple, list, set, frozenset):
        args = [a for a in typing.get_args(tp) if a is not Ellipsis]
        return {"type": "array", "items": type_schema(args[0], depth + 1) if len(set(args)) == 1 else {}}
    if isinstance(tp, type) and issubclass(tp, Mapping):
        return {"type": "object"}
    return {"description": f"{getattr(tp, '__name__', tp)} (written with its repr when it is not plain data)"}


def encoded(schema: dict[str, Any]) -> bytes:
    return json.dumps(schema, separators=(",", ":")).encode()
