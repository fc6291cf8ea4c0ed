"""channels: the publisher's sinks, transforms between the fixed frames, the camera's rotation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.replay import _wire, decode_fields, field_numbers
from vfgrasp_bt.app import channels as ch
from vfgrasp_bt.core.camera_mount import CameraInHand
from vfgrasp_bt.core.types import Pose


class ListSink:
    def __init__(self):
        self.channels, self.messages = [], []

    def add_channel(self, spec):
        self.channels.append(spec.topic)

    def write(self, messages):
        self.messages.extend(messages)

    def close(self):
        pass


def test_one_publisher_many_sinks():
    pub = ch.Publisher(ch.channel_specs())
    a, b = ListSink(), ListSink()
    pub.add_sink(a)
    pub.publish("/tree", 5, b"{}")
    pub.add_sink(b)
    pub.publish("/tree", 6, b"{}")
    pub.remove_sink(a)
    pub.publish_many([("/tree", 7, b"{}"), ("/events", 8, b"")])
    assert a.channels == b.channels and "/camera/color" in a.channels
    assert [m[1] for m in a.messages] == [5, 6] and [m[1] for m in b.messages] == [6, 7, 8]
    with pytest.raises(KeyError, match="no channel '/nope'"):
        pub.publish("/nope", 0, b"")


def rotate(q: dict[str, float], v: np.ndarray) -> np.ndarray:
    w, x, y, z = q["w"], q["x"], q["y"], q["z"]
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    return r @ v


@pytest.mark.parametrize("position", [(0.0, -80.0, 60.0), (10.0, 70.0, -5.0), (0.0, 0.0, 100.0)])
def test_the_camera_rotation_as_a_quaternion(position):
    mount = CameraInHand(position, (0.0, 0.0, 0.0))
    qd = dict(zip("xyzw", ch.quaternion(mount.rotation()), strict=True))
    assert math.isclose(sum(v * v for v in qd.values()), 1.0, rel_tol=1e-9)
    for axis in range(3):
        e = np.eye(3)[axis]
        assert np.allclose(rotate(qd, e), mount.rotation() @ e)


def test_transforms_name_the_fixed_frames():
    from foxglove import messages as fm

    data = ch.transforms(7, Pose(250.0, 0.0, 120.0, 90.0), CameraInHand((0.0, -80.0, 60.0)),
                         {"left": 0.25, "right": 1.0}, 60.0)
    schema = fm.FrameTransforms.get_schema()
    assert field_numbers(bytes(schema.data), "foxglove.FrameTransforms")["transforms"][0] == 1
    parts = [decode_fields("foxglove.FrameTransform", bytes(schema.data), v) for n, v in _wire(data) if n == 1]
    pairs = [(p["parent_frame_id"], p["child_frame_id"]) for p in parts]
    assert pairs == [("world", "arm"), ("arm", "hand"), ("hand", "camera"), ("hand", "left_fingertip"),
                     ("hand", "right_fingertip")]
    tips = [decode_fields("foxglove.Vector3", bytes(schema.data), p["translation"]) for p in parts[3:]]
    assert tips[0].get("x") == pytest.approx(-0.045) and tips[1].get("x", 0.0) == 0.0


def test_depth_in_millimetres_rounds_and_keeps_holes():
    from drivers.mock import ManualClock, MockCamera

    cam = MockCamera(ManualClock(), width=4, height=2)
    cam.start()
    f = cam.read(1.0)
    f.depth[0, :3] = [0, 15, 65535]
    assert ch.depth_mm(f)[0, :3].tolist() == [0, 2, 6554]
