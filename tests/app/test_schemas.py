"""schemas: the JSON channels' schemas describe every field; types map to what to_jsonable writes."""

from __future__ import annotations

import dataclasses
import enum
from typing import Any

import numpy as np

from vfgrasp_bt.app.schemas import JSON_SCHEMAS, blackboard_schema, type_schema
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.ifg import IfGThresholds
from vfgrasp_bt.core.types import ArmMode, Frame, PerFinger, Pose


def walk(schema: dict, path: str = ""):
    for name, prop in schema.get("properties", {}).items():
        yield f"{path}/{name}", prop
        yield from walk(prop, f"{path}/{name}")
        if isinstance(prop.get("items"), dict):
            yield from walk(prop["items"], f"{path}/{name}[]")


def test_every_field_of_the_typed_channels_has_a_type_and_a_description():
    for topic, schema in JSON_SCHEMAS.items():
        assert schema["title"].startswith("vfgrasp.") and schema["description"], topic
        for path, prop in walk(schema):
            assert "type" in prop, f"{topic}{path}"
            assert prop.get("description"), f"{topic}{path}"


def test_units_are_in_the_descriptions():
    text = str(JSON_SCHEMAS)
    for unit in ("(mA)", "(mm)", "(deg)", "(N)", "(px)", "(ms)", "(s)"):
        assert unit in text, unit


class Colour(enum.Enum):
    RED = "red"


@dataclasses.dataclass(frozen=True)
class Thing:
    pose: Pose
    mode: ArmMode
    ratio: float | None
    names: tuple[str, ...]
    by: dict[str, int]
    colour: Colour
    mask: np.ndarray
    anything: Any


def test_type_schema_follows_to_jsonable():
    s = type_schema(Thing)
    p = s["properties"]
    assert s["title"] == "Thing" and p["pose"]["properties"]["x_mm"] == {"title": "x_mm", "type": ["number", "null"]}
    assert p["mode"] == {"title": "mode", "type": "string", "enum": ["disabled", "idle", "moving", "error"]}
    assert p["ratio"]["anyOf"] == [{"type": ["number", "null"]}, {"type": "null"}]
    assert p["names"]["items"] == {"type": "string"} and p["by"]["additionalProperties"] == {"type": "integer"}
    assert p["colour"]["enum"] == ["red"] and p["mask"]["type"] == ["array", "object"]
    assert type_schema(PerFinger)["properties"] == {"left": {"type": "number"}, "right": {"type": "number"}}
    assert type_schema(Frame)["properties"]["index"] == {"type": "integer"}
    assert type_schema(IfGThresholds)["properties"]["ifg3"]["description"] == (
        "mean 3D displacement of object points per frame (mm)")


def test_the_blackboard_schema_names_every_key_with_its_doc():
    values = blackboard_schema()["properties"]["values"]["properties"]
    assert set(values) == set(K.SCHEMA)
    assert values[K.ITEM_RISE_MM]["description"].startswith(K.SCHEMA[K.ITEM_RISE_MM].doc)
    assert values[K.HAND_STATE]["properties"]["fingers"]["type"] == "object"
