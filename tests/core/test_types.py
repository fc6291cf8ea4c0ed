"""types: camera geometry, frames, poses and hand states."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vfgrasp_bt.core.types import FINGERS, ArmMode, ArmState, FingerState, Frame, HandState, Intrinsics, Pose

INTR = Intrinsics(424, 240, 213.3, 213.3, 211.5, 119.5)


def test_deproject_project_round_trip():
    rng = np.random.default_rng(3)
    for u, v, z in zip(rng.uniform(0, 424, 50), rng.uniform(0, 240, 50), rng.uniform(0.05, 2.0, 50),
                       strict=True):
        x, y, z2 = INTR.deproject(u, v, z)
        assert z2 == z
        pu, pv = INTR.project(x, y, z)
        assert pu == pytest.approx(u, abs=1e-9)
        assert pv == pytest.approx(v, abs=1e-9)


def test_deproject_principal_point_is_on_axis_and_sign_convention():
    assert INTR.deproject(211.5, 119.5, 0.3) == (0.0, 0.0, 0.3)
    x, y, _ = INTR.deproject(211.5 + 213.3, 119.5 - 213.3, 0.5)  # one focal length right and up
    assert x == pytest.approx(0.5)
    assert y == pytest.approx(-0.5)


def test_camera_matrix():
    k = INTR.camera_matrix()
    assert k.shape == (3, 3)
    np.testing.assert_allclose(k, [[213.3, 0, 211.5], [0, 213.3, 119.5], [0, 0, 1]])


def _frame(depth: np.ndarray, scale: float = 1e-4) -> Frame:
    h, w = depth.shape
    return Frame(np.zeros((h, w, 3), np.uint8), depth, scale, INTR, 1.25, 7)


def test_frame_depth_m_and_shape():
    depth = np.array([[0, 1000], [2500, 65535]], np.uint16)
    f = _frame(depth)
    d = f.depth_m()
    assert d.dtype == np.float32
    np.testing.assert_allclose(d, [[0.0, 0.1], [0.25, 6.5535]], rtol=1e-6)
    assert d[0, 0] == 0.0  # no measurement stays 0
    assert f.shape == (2, 2)
    assert (f.timestamp_s, f.index) == (1.25, 7)


def test_frame_is_frozen():
    f = _frame(np.zeros((2, 2), np.uint16))
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.index = 3  # type: ignore[misc]


def test_pose_helpers():
    p = Pose(10.0, 20.0, 30.0, 45.0)
    assert p.as_tuple() == (10.0, 20.0, 30.0, 45.0)
    assert Pose(1, 2, 3).r_deg == 0.0
    assert p.distance_mm(Pose(13.0, 24.0, 30.0, -90.0)) == pytest.approx(5.0)  # rotation is ignored
    assert p.distance_mm(Pose(10.0, 20.0, 42.0)) == pytest.approx(12.0)
    assert p.distance_mm(p) == 0.0
    assert p.offset(dz_mm=5.0) == Pose(10.0, 20.0, 35.0, 45.0)
    assert p.offset(1, -2, 3, dr_deg=-45) == Pose(11.0, 18.0, 33.0, 0.0)
    assert p == Pose(10.0, 20.0, 30.0, 45.0)  # a value: compares by content, hashable
    assert hash(p) == hash(Pose(10.0, 20.0, 30.0, 45.0))


def test_hand_state_closure_and_error():
    ok = HandState({"left": FingerState(0.2), "right": FingerState(0.4, 120.0, True)}, 3.0)
    assert ok.closure("left") == 0.2 and ok.closure("right") == 0.4
    assert ok.error is None
    bad = HandState({"left": FingerState(0.2, error="overload"), "right": FingerState(0.4, error="overheat")})
    assert bad.error == "left: overload; right: overheat"
    one = HandState({"left": FingerState(0.2), "right": FingerState(0.4, error="overload")})
    assert one.error == "right: overload"
    with pytest.raises(KeyError):
        ok.closure("thumb")


def test_defaults():
    assert FINGERS == ("left", "right")
    s = ArmState(Pose(0, 0, 0))
    assert s.mode is ArmMode.IDLE and s.error is None
    assert ArmMode("moving") is ArmMode.MOVING and ArmMode.ERROR == "error"


def test_per_finger_reads_like_an_immutable_mapping():
    from vfgrasp_bt.core.types import PerFinger

    v = PerFinger({"left": 1, "right": 2.5})
    assert v["left"] == 1.0 and isinstance(v["left"], float)
    assert v.get("thumb", 0.0) == 0.0 and list(v) == ["left", "right"] and len(v) == 2
    assert v == {"left": 1.0, "right": 2.5} and dict(v) == {"left": 1.0, "right": 2.5}
    assert PerFinger(left=3.0) == PerFinger({"left": 3.0})
    with pytest.raises(TypeError):
        v["left"] = 0.0  # type: ignore[index]
    with pytest.raises(AttributeError):
        v.extra = 1  # type: ignore[attr-defined]
