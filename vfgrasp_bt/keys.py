"""The one blackboard schema: every key's path, type and meaning.

Behaviours name the keys they read and write from here; the recipe loader checks data flow
against it and `vfgrasp behaviours` documents it. Types are dotted names resolved lazily so this
module stays at the bottom of the layering. Keys written by the implicit `sense` / `perceive`
children are `implicit`; some of them only carry a value once another key exists (`requires`),
e.g. the object observation needs the object's colour model.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass


@dataclass(frozen=True)
class Key:
    path: str
    type: str
    doc: str
    implicit: bool = False
    requires: tuple[str, ...] = ()

    def resolve_type(self) -> type:
        module, _, name = self.type.rpartition(".")
        if not module:
            return {"float": float, "int": int, "bool": bool, "str": str, "dict": dict,
                    "list": list}[name]
        return getattr(importlib.import_module(module), name)


CAMERA_FRAME = "/camera/frame"
HAND_STATE = "/hand/state"
ARM_STATE = "/arm/state"
FORCE_N = "/force/measured_n"
CLOCK_S = "/clock/now_s"
HAND_OBS = "/hand/obs"
OBJECT_OBS = "/object/obs"
CONTACT = "/contact"
BACKGROUND = "/scene/background"
OBJECT_PRESENT = "/scene/object_present"
OBJECT_MODEL = "/object/model"
CONTACT_CLOSURE = "/grasp/contact_closure"
GRASP_DECISION = "/grasp/decision"
IFG = "/grasp/ifg"
GUARD_EVENTS = "/lift/guard_events"
REGRASP_REQUEST = "/grasp/regrasp_request"
REGRASP_COUNT = "/grasp/regrasp_count"
STIFFNESS = "/object/stiffness"
FORCE_TARGET = "/force/target_n"

_T = "vfgrasp_bt.types"
_P = "vfgrasp_bt.perception"

SCHEMA: dict[str, Key] = {}


def register_key(key: Key) -> Key:
    """Add a key to the schema (plugins may add their own); re-registering the same key is a no-op."""
    old = SCHEMA.get(key.path)
    if old is not None and old != key:
        raise ValueError(f"blackboard key {key.path} is already registered with another definition")
    SCHEMA[key.path] = key
    return key


for _k in (
    Key(CAMERA_FRAME, f"{_T}.Frame", "latest RGB-D frame from the camera", implicit=True),
    Key(HAND_STATE, f"{_T}.HandState", "finger closures (0 open .. 1), currents (mA)", implicit=True),
    Key(ARM_STATE, f"{_T}.ArmState", "arm pose (mm, deg) and mode", implicit=True),
    Key(FORCE_N, "dict", "contact force per finger (N), when the cell has a force source",
        implicit=True),
    Key(CLOCK_S, "float", "cell clock at this tick (s)", implicit=True),
    Key(HAND_OBS, f"{_P}.segmentation.HandObservation",
        "hand mask, per-finger centroids and areas (px)", implicit=True),
    Key(OBJECT_OBS, f"{_P}.segmentation.ObjectObservation",
        "object mask, contour, centroid (px), area (px^2), orientation (deg)", implicit=True,
        requires=(OBJECT_MODEL,)),
    Key(CONTACT, f"{_P}.contact.Contact", "per-finger hand/object contour overlap (px)",
        implicit=True, requires=(OBJECT_MODEL,)),
    Key(BACKGROUND, f"{_P}.segmentation.Background", "background model (grey + depth) of the empty scene"),
    Key(OBJECT_PRESENT, "bool", "an object has appeared in front of the background"),
    Key(OBJECT_MODEL, f"{_P}.segmentation.ObjectModel", "the object's colour model (HSV ranges)"),
    Key(CONTACT_CLOSURE, "dict", "finger closure at first contact, per finger"),
    Key(GRASP_DECISION, "dict", "which grasp index ended the squeeze, its value and threshold"),
    Key(IFG, "dict", "latest IfG1-4 values during the squeeze"),
    Key(GUARD_EVENTS, "list", "drop / rotation guard detections during the lift"),
    Key(REGRASP_REQUEST, "str", "why a regrasp was requested ('' when none)"),
    Key(REGRASP_COUNT, "int", "regrasps done in this run"),
    Key(STIFFNESS, "dict", "estimated stiffness (N/mm), modulus (Pa), class and fit quality"),
    Key(FORCE_TARGET, "dict", "force-servo target per finger (N)"),
):
    register_key(_k)

# Keys added with the grasp stages (issue 5).
PERCEPTION_SETTINGS = "/perception/settings"
OBSERVATION = "/perception/observation"
GRASP_APPROACH = "/grasp/approach_pose"

for _k in (
    Key(PERCEPTION_SETTINGS, f"{_P}.settings.PerceptionSettings",
        "the recipe's perception settings, shared by every stage that calls perception", implicit=True),
    Key(OBSERVATION, f"{_P}.pipeline.Observation",
        "this frame's whole observation (hand, object, contact) for overlays", implicit=True),
    Key(GRASP_APPROACH, f"{_T}.Pose", "arm pose the grasp was approached from (regrasp returns here)"),
):
    register_key(_k)

# Keys added with stiffness recognition, the force servo and in-hand moves (issue 7).
FORCE_SERVO = "/force/servo"
HAND_SHIFT = "/hand/shift_closure"
ITEM_SIZE = "/object/size"
GRASP_PRESHAPE = "/grasp/preshape"

for _k in (
    Key(FORCE_SERVO, "dict", "force servo state: time (s), settled, error per finger (N), commanded closure"),
    Key(HAND_SHIFT, "dict", "differential closure offset per finger that force_hold adds (in-hand moves)"),
    Key(ITEM_SIZE, f"{_P}.item_size.ItemSize",
        "the item's size in the hand frame (mm) measured against the empty scene before the hand moved"),
    Key(GRASP_PRESHAPE, "dict", "the chosen approach: fingers' pre-shape closure, height offset (mm) from the "
        "grasp pose, set-down speed; regrasp, place and release open no further than the pre-shape"),
):
    register_key(_k)
