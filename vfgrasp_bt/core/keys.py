"""The one blackboard schema: every key's path, type and meaning.

Behaviours name the keys they read and write from here; the recipe loader checks data flow
against it and `vfgrasp behaviours` documents it. Types are dotted names resolved lazily, so this
module imports nothing and stays at the bottom of the layering. Keys written by the implicit
`sense` / `perceive` children are `implicit`; some of them only carry a value once another key
exists (`requires`), e.g. the object observation needs the object's colour model.

A plugin registers its own keys with `register_key(Key(path, "my_package.types.MyValue", doc))`
at import time (in the module that defines its behaviour), before the recipe loader checks data
flow; re-registering the same definition is a no-op, a different one is refused.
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


SCHEMA: dict[str, Key] = {}


def register_key(key: Key) -> Key:
    """Add a key to the schema (plugins may add their own); re-registering the same key is a no-op."""
    old = SCHEMA.get(key.path)
    if old is not None and old != key:
        raise ValueError(f"blackboard key {key.path} is already registered with another definition")
    SCHEMA[key.path] = key
    return key


_T = "vfgrasp_bt.core.types"
_P = "vfgrasp_bt.core.perception"

# sensing and perception, every cycle (the implicit `sense` and `perceive` children)
CAMERA_FRAME = "/camera/frame"
HAND_STATE = "/hand/state"
ARM_STATE = "/arm/state"
FORCE_N = "/force/measured_n"
CLOCK_S = "/clock/now_s"
PERCEPTION_SETTINGS = "/perception/settings"
HAND_OBS = "/hand/obs"
OBJECT_OBS = "/object/obs"
CONTACT = "/contact"
OBSERVATION = "/perception/observation"
# the scene and the object, before the grasp
BACKGROUND = "/scene/background"
OBJECT_PRESENT = "/scene/object_present"
OBJECT_MODEL = "/object/model"
ITEM_SIZE = "/object/size"
GRASP_APPROACH = "/grasp/approach_pose"
GRASP_PRESHAPE = "/grasp/preshape"
# closing, squeezing and regrasping
CONTACT_CLOSURE = "/grasp/contact_closure"
IFG = "/grasp/ifg"
GRASP_DECISION = "/grasp/decision"
REGRASP_REQUEST = "/grasp/regrasp_request"
REGRASP_COUNT = "/grasp/regrasp_count"
# carrying: lift, place and their guards
GUARD_EVENTS = "/lift/guard_events"
HELD_GRIP = "/hand/held_grip"
ITEM_DROPPED = "/grasp/item_dropped"
ITEM_RISE_MM = "/grasp/item_rise_mm"
GRIP_EXHAUSTED = "/grasp/grip_exhausted"
PLACE_HELD_AT = "/place/held_at"
PLACE_LET_GO_AT = "/place/let_go_at"
PLACE_LYING_TOP = "/place/lying_top_mm"
SETTING_DOWN = "/place/setting_down"
# stiffness recognition and the force servo
STIFFNESS = "/object/stiffness"
FORCE_TARGET = "/force/target_n"
FORCE_SERVO = "/force/servo"
HOLD_AT_CEILING = "/force/at_ceiling"
HAND_SHIFT = "/hand/shift_closure"

for _k in (
    Key(CAMERA_FRAME, f"{_T}.Frame", "latest RGB-D frame from the camera", implicit=True),
    Key(HAND_STATE, f"{_T}.HandState", "finger closures (0 open .. 1), currents (mA)", implicit=True),
    Key(ARM_STATE, f"{_T}.ArmState", "arm pose (mm, deg) and mode", implicit=True),
    Key(FORCE_N, f"{_T}.PerFinger", "contact force per finger (N), when the cell has a force source",
        implicit=True),
    Key(CLOCK_S, "float", "cell clock at this tick (s)", implicit=True),
    Key(PERCEPTION_SETTINGS, f"{_P}.settings.PerceptionSettings",
        "the recipe's perception settings, shared by every stage that calls perception", implicit=True),
    Key(HAND_OBS, f"{_P}.segmentation.HandObservation",
        "hand mask, per-finger centroids and areas (px)", implicit=True),
    Key(OBJECT_OBS, f"{_P}.segmentation.ObjectObservation",
        "object mask, contour, centroid (px), area (px^2), orientation (deg)", implicit=True,
        requires=(OBJECT_MODEL,)),
    Key(CONTACT, f"{_P}.contact.Contact", "per-finger hand/object contour overlap (px)",
        implicit=True, requires=(OBJECT_MODEL,)),
    Key(OBSERVATION, f"{_P}.pipeline.Observation",
        "this frame's whole observation (hand, object, contact) for overlays", implicit=True),
    Key(BACKGROUND, f"{_P}.background.Background", "background model (grey + depth) of the empty scene"),
    Key(OBJECT_PRESENT, "bool", "an object has appeared in front of the background"),
    Key(OBJECT_MODEL, f"{_P}.colour_model.ObjectModel", "the object's colour model (HSV ranges)"),
    Key(ITEM_SIZE, f"{_P}.item_size.ItemSize",
        "the item's size in the hand frame (mm) measured against the empty scene before the hand moved"),
    Key(GRASP_APPROACH, f"{_T}.Pose", "arm pose the grasp was approached from (regrasp returns here)"),
    Key(GRASP_PRESHAPE, "vfgrasp_bt.core.preshape.Preshape", "the chosen approach: fingers' pre-shape closure, "
        "height offset (mm) from the grasp pose, set-down speed; regrasp, place and release open no further than the "
        "pre-shape"),
    Key(CONTACT_CLOSURE, f"{_T}.PerFinger", "finger closure at first contact, per finger"),
    Key(IFG, f"{_P}.ifg.IfGValues", "latest IfG1-4 values during the squeeze"),
    Key(GRASP_DECISION, f"{_P}.ifg.GraspDecision", "which grasp index ended the squeeze, its value and threshold"),
    Key(REGRASP_REQUEST, "str", "why a regrasp was requested ('' when none)"),
    Key(REGRASP_COUNT, "int", "regrasps done in this run"),
    Key(GUARD_EVENTS, f"{_P}.grip_watch.GuardEvent", "drop / rotation guard detections during the lift"),
    Key(HELD_GRIP, f"{_T}.PerFinger", "finger closures the lift ended with (tightenings included), for place"),
    Key(ITEM_DROPPED, "str", "why the item was seen leaving the hand after the lift began ('' when not)"),
    Key(ITEM_RISE_MM, "float", "how far the item's top rose above the table during the lift (mm, from depth "
        "through the camera mount; absent without one)"),
    Key(GRIP_EXHAUSTED, "str", "why no grip the limits allow carries the item (a probe found it too soft to "
        "carry): a regrasp would press it again for nothing ('' when not)"),
    Key(SETTING_DOWN, "bool", "the place has begun opening the fingers onto the table: a grip servo running "
        "beside it lets the hand go"),
    Key(PLACE_HELD_AT, f"{_P}.place_check.ItemSpot",
        "where the item was in the hand frame (mm) as the place began, carried: where it should stand once set "
        "down at the place pose (absent without a camera mount or depth)"),
    Key(PLACE_LET_GO_AT, f"{_P}.place_check.ItemSpot",
        "where the item was in the world (mm) as the fingers began to let it go: at the end of the descent, "
        "followed down while it sinks onto the table with slowly opening pads; an item standing lower after the "
        "release fell from the hand (absent without a camera mount or depth)"),
    Key(PLACE_LYING_TOP, "float",
        "how high the item's top stands in the world (mm) when it lies at the place pose as it lay when picked "
        "(the place's table under the grasp height as at the pick, plus the item's measured height; absent "
        "without the item's size)"),
    Key(STIFFNESS, "vfgrasp_bt.core.stiffness_probe.StiffnessEstimate",
        "estimated stiffness (N/mm), modulus (Pa), class and fit quality"),
    Key(FORCE_TARGET, f"{_T}.PerFinger", "force-servo target per finger (N)"),
    Key(FORCE_SERVO, "vfgrasp_bt.core.force_servo.ServoState",
        "force servo state: time (s), settled, error per finger (N), commanded closure"),
    Key(HOLD_AT_CEILING, "bool", "the force servo's target is at its ceiling: a slip can no longer raise it"),
    Key(HAND_SHIFT, f"{_T}.PerFinger", "differential closure offset per finger that force_hold adds (in-hand moves)"),
):
    register_key(_k)
