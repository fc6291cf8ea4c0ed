"""keys: the blackboard schema, type resolution and plugin registration."""

from __future__ import annotations

import pytest

from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.grip_watch import GuardEvent
from vfgrasp_bt.core.types import ArmState, Frame, HandState, Pose


def test_schema_paths_are_absolute_unique_and_documented():
    assert len(K.SCHEMA) >= 19
    for path, key in K.SCHEMA.items():
        assert key.path == path
        assert path.startswith("/") and " " not in path
        assert key.doc, path
        for req in key.requires:
            assert req in K.SCHEMA, f"{path} requires unknown key {req}"


def test_core_keys():
    assert K.SCHEMA[K.CAMERA_FRAME].implicit
    assert K.SCHEMA[K.HAND_STATE].implicit and K.SCHEMA[K.ARM_STATE].implicit
    assert not K.SCHEMA[K.CONTACT_CLOSURE].implicit
    assert K.SCHEMA[K.OBJECT_OBS].requires == (K.OBJECT_MODEL,)
    assert K.CAMERA_FRAME == "/camera/frame" and K.REGRASP_COUNT == "/grasp/regrasp_count"


def test_resolve_type_for_builtins():
    expected = {"float": float, "int": int, "bool": bool, "str": str, "dict": dict, "list": list}
    for name, tp in expected.items():
        assert K.Key("/x", name, "doc").resolve_type() is tp
    assert K.SCHEMA[K.CLOCK_S].resolve_type() is float
    assert K.SCHEMA[K.REGRASP_COUNT].resolve_type() is int


def test_resolve_type_for_dotted_names():
    assert K.SCHEMA[K.CAMERA_FRAME].resolve_type() is Frame
    assert K.SCHEMA[K.HAND_STATE].resolve_type() is HandState
    assert K.SCHEMA[K.ARM_STATE].resolve_type() is ArmState
    assert K.Key("/p", "vfgrasp_bt.core.types.Pose", "d").resolve_type() is Pose
    assert K.SCHEMA[K.GUARD_EVENTS].resolve_type() is GuardEvent, "a tuple of them"


def test_resolve_type_unknown():
    with pytest.raises(KeyError):
        K.Key("/x", "complex128", "doc").resolve_type()
    with pytest.raises(AttributeError):
        K.Key("/x", "vfgrasp_bt.core.types.NoSuchType", "doc").resolve_type()


@pytest.fixture
def scratch_key():
    path = "/test_keys/scratch"
    yield path
    K.SCHEMA.pop(path, None)


def test_register_key_adds_and_is_idempotent(scratch_key):
    key = K.Key(scratch_key, "float", "a plugin's value (mm)")
    assert K.register_key(key) is key
    assert K.SCHEMA[scratch_key] is key
    assert K.register_key(K.Key(scratch_key, "float", "a plugin's value (mm)")) == key  # same definition


def test_register_key_conflict(scratch_key):
    K.register_key(K.Key(scratch_key, "float", "a plugin's value (mm)"))
    with pytest.raises(ValueError) as e:
        K.register_key(K.Key(scratch_key, "int", "something else"))
    assert str(e.value) == f"blackboard key {scratch_key} is already registered with another definition"
    assert K.SCHEMA[scratch_key].type == "float"


def test_register_key_conflict_on_builtin():
    with pytest.raises(ValueError, match="already registered"):
        K.register_key(K.Key(K.CAMERA_FRAME, "dict", "not a frame"))
    assert K.SCHEMA[K.CAMERA_FRAME].resolve_type() is Frame
