"""The run log's channels and the one point that publishes them.

Every message is encoded once and handed to each sink: the run folder's `log.mcap` journal, and
with `vfgrasp run --live` the Foxglove WebSocket server. Images, calibration, transforms and
events use Foxglove's well-known protobuf schemas (from foxglove-sdk); the rest are JSON
channels whose JSON schema (`schemas.py`) describes every field. docs/records.md lists them.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from foxglove import messages as fm

from vfgrasp_bt.app import schemas
from vfgrasp_bt.core.camera_mount import CameraInHand
from vfgrasp_bt.core.types import FINGERS, Frame, Pose

WORLD, ARM, HAND, CAMERA = "world", "arm", "hand", "camera"
FINGERTIPS = {f: f"{f}_fingertip" for f in FINGERS}
"""The fixed frame ids: the arm's base (world), its tool (arm), the hand (the tool frame: origin at
the TCP between the pads), the camera's optical frame and each fingertip."""


@dataclass(frozen=True)
class ChannelSpec:
    topic: str
    schema_name: str
    schema_encoding: str  # "protobuf" or "jsonschema"
    schema_data: bytes
    message_encoding: str  # "protobuf" or "json"
    doc: str


def _proto(topic: str, message: type, doc: str) -> ChannelSpec:
    schema = message.get_schema()
    return ChannelSpec(topic, schema.name, schema.encoding, bytes(schema.data), "protobuf", doc)


def _json(topic: str, schema: dict[str, Any], doc: str) -> ChannelSpec:
    return ChannelSpec(topic, schema["title"], "jsonschema", schemas.encoded(schema), "json", doc)


def channel_specs() -> list[ChannelSpec]:
    """Every channel a run log holds, in the order they are registered (docs/records.md)."""
    j = schemas.JSON_SCHEMAS
    return [
        _proto("/camera/color", fm.CompressedImage, "colour frame (PNG, or JPEG with --image-format jpeg)"),
        _proto("/camera/depth", fm.RawImage, "depth, 16UC1 in millimetres (0: no measurement)"),
        _proto("/camera/depth/raw", fm.CompressedImage,
               "depth in the camera's own units as a 16-bit PNG (lossless, for replay; scale on /camera/frame)"),
        _proto("/camera/calibration", fm.CameraCalibration, "pinhole intrinsics of each recorded frame"),
        _proto("/camera/annotations", fm.ImageAnnotations, "perception on the colour image: finger centroids, "
                                                          "the object's contour and centroid"),
        _json("/camera/frame", j["/camera/frame"], "index, capture time and depth scale of each recorded frame"),
        _proto("/tf", fm.FrameTransforms, "world -> arm -> hand -> camera and fingertips, every cycle"),
        _json("/hand/state", j["/hand/state"], "the hand as read each cycle"),
        _json("/hand/closure", j["/hand/closure"], "measured and commanded closure per finger"),
        _json("/arm/state", j["/arm/state"], "the arm as read each cycle"),
        _json("/force", j["/force"], "measured and target force per finger (N)"),
        _json("/grasp/ifg", j["/grasp/ifg"], "IfG1-4 and their thresholds while the squeeze runs"),
        _json("/guards", j["/guards"], "drop / rotation guard detections and the item's state during the carry"),
        _json("/tree", j["/tree"], "every node's path, tag, status and feedback after each tick"),
        _json("/blackboard", schemas.blackboard_schema(), "every declared blackboard key with a value"),
        _json("/runner/cycle", j["/runner/cycle"], "per-cycle timing: read, perceive, tick, act, total (ms)"),
        _proto("/events", fm.Log, "stage events (contact, grasp decision, guard detections, failures, safe state)"),
    ]


class Sink(Protocol):
    """Where published messages go (the run's journal, the live server)."""

    def add_channel(self, spec: ChannelSpec) -> None: ...
    def write(self, messages: Sequence[tuple[str, int, bytes]]) -> None:
        """Messages (topic, log time ns, data), in order."""
    def close(self) -> None: ...


class Publisher:
    """One publishing point, several sinks: `publish` writes one encoded message to every sink.
    The control loop and the frame encoder publish from two threads; writes are serialised."""

    def __init__(self, specs: Sequence[ChannelSpec]):
        self.specs = {s.topic: s for s in specs}
        self.sinks: list[Sink] = []
        self._lock = threading.Lock()

    def add_sink(self, sink: Sink) -> None:
        with self._lock:
            for spec in self.specs.values():
                sink.add_channel(spec)
            self.sinks.append(sink)

    def remove_sink(self, sink: Sink) -> None:
        with self._lock:
            self.sinks = [s for s in self.sinks if s is not sink]

    def publish(self, topic: str, log_time_ns: int, data: bytes) -> None:
        self.publish_many([(topic, log_time_ns, data)])

    def publish_many(self, messages: Sequence[tuple[str, int, bytes]]) -> None:
        """Messages (topic, log time ns, data) that belong together (one cycle's, one frame's): a
        sink may write them at once (the journal shows them in one step)."""
        for topic, _ns, _data in messages:
            if topic not in self.specs:
                raise KeyError(f"no channel {topic!r}")
        with self._lock:
            for sink in self.sinks:
                sink.write(messages)


# protobuf messages -------------------------------------------------------------------------------
def stamp(ns: int) -> fm.Timestamp:
    return fm.Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def compressed_image(ns: int, data: bytes, fmt: str) -> bytes:
    return fm.CompressedImage(timestamp=stamp(ns), frame_id=CAMERA, data=data, format=fmt).encode()


def depth_mm(frame: Frame) -> np.ndarray:
    """The frame's depth in millimetres (uint16, rounded; 0 stays 0: no measurement)."""
    mm = np.rint(frame.depth.astype(np.float64) * (frame.depth_scale_m * 1000.0))
    return np.clip(mm, 0, 65535).astype(np.uint16)


def raw_depth_image(ns: int, frame: Frame) -> bytes:
    mm = np.ascontiguousarray(depth_mm(frame).astype("<u2"))
    h, w = mm.shape
    return fm.RawImage(timestamp=stamp(ns), frame_id=CAMERA, width=w, height=h, encoding="16UC1", step=2 * w,
                       data=mm.tobytes()).encode()


def calibration(ns: int, frame: Frame) -> bytes:
    i = frame.intrinsics
    return fm.CameraCalibration(
        timestamp=stamp(ns), frame_id=CAMERA, width=i.width, height=i.height, distortion_model="plumb_bob",
        D=[float(c) for c in i.coeffs], K=[i.fx, 0.0, i.ppx, 0.0, i.fy, i.ppy, 0.0, 0.0, 1.0],
        R=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        P=[i.fx, 0.0, i.ppx, 0.0, 0.0, i.fy, i.ppy, 0.0, 0.0, 0.0, 1.0, 0.0]).encode()


_GREEN = fm.Color(r=0.1, g=0.9, b=0.2, a=1.0)
_ORANGE = fm.Color(r=1.0, g=0.55, b=0.0, a=1.0)
MAX_CONTOUR_POINTS = 64


def annotations(ns: int, obs: Any) -> bytes:
    """Finger centroids (green circles), the object's contour and centroid (orange)."""
    circles, points = [], []
    for f in obs.hand.fingers.values():
        if f.centroid_px is not None:
            circles.append(fm.CircleAnnotation(timestamp=stamp(ns), position=fm.Point2(x=float(f.centroid_px[0]),
                                               y=float(f.centroid_px[1])), diameter=8.0, thickness=2.0,
                                               outline_color=_GREEN))
    obj = obs.obj
    if obj is not None:
        circles.append(fm.CircleAnnotation(timestamp=stamp(ns), position=fm.Point2(x=float(obj.centroid_px[0]),
                                           y=float(obj.centroid_px[1])), diameter=6.0, thickness=2.0,
                                           outline_color=_ORANGE))
        contour = np.asarray(obj.contour).reshape(-1, 2)
        if len(contour) >= 3:
            step = max(1, math.ceil(len(contour) / MAX_CONTOUR_POINTS))
            pts = [fm.Point2(x=float(x), y=float(y)) for x, y in contour[::step]]
            points.append(fm.PointsAnnotation(timestamp=stamp(ns), type=fm.PointsAnnotationType.LineLoop,
                                              points=pts, outline_color=_ORANGE, thickness=2.0))
    return fm.ImageAnnotations(circles=circles, points=points).encode()


def quaternion(m: np.ndarray) -> tuple[float, float, float, float]:
    """A rotation matrix's unit quaternion (x, y, z, w) (Shepperd's method: stable for every rotation)."""
    t = float(np.trace(m))
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        w, x, y, z = 0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x, y, z = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x, y, z = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x, y, z = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s
    return float(x), float(y), float(z), float(w)


def _transform(ns: int, parent: str, child: str, xyz_m: Sequence[float],
               xyzw: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)) -> fm.FrameTransform:
    x, y, z, w = xyzw
    return fm.FrameTransform(timestamp=stamp(ns), parent_frame_id=parent, child_frame_id=child,
                             translation=fm.Vector3(x=float(xyz_m[0]), y=float(xyz_m[1]), z=float(xyz_m[2])),
                             rotation=fm.Quaternion(x=x, y=y, z=z, w=w))


def transforms(ns: int, pose: Pose | None, mount: CameraInHand | None, closure: Mapping[str, float] | None,
               travel_mm_per_closure: float) -> bytes:
    """world -> arm (the tool pose), arm -> hand (the same frame), hand -> camera (the cell's
    camera_in_hand mount), hand -> each fingertip. A fingertip sits on the closing axis, `travel`
    mm per unit of opening from the TCP (left at -x): the hand's geometry to first order."""
    out = []
    if pose is not None:
        half = math.radians(pose.r_deg) / 2
        out.append(_transform(ns, WORLD, ARM, (pose.x_mm / 1000, pose.y_mm / 1000, pose.z_mm / 1000),
                              (0.0, 0.0, math.sin(half), math.cos(half))))
    out.append(_transform(ns, ARM, HAND, (0.0, 0.0, 0.0)))
    if mount is not None:
        out.append(_transform(ns, HAND, CAMERA, [v / 1000 for v in mount.position_mm], quaternion(mount.rotation())))
    if closure is not None:
        for f, sign in zip(FINGERS, (-1.0, 1.0), strict=True):
            c = min(1.0, max(0.0, float(closure.get(f, 0.0))))
            out.append(_transform(ns, HAND, FINGERTIPS[f], (sign * (1.0 - c) * travel_mm_per_closure / 1000, 0.0, 0.0)))
    return fm.FrameTransforms(transforms=out).encode()


LEVELS = {"info": fm.LogLevel.Info, "warning": fm.LogLevel.Warning, "error": fm.LogLevel.Error}


def log_message(ns: int, name: str, message: str, level: str = "info") -> bytes:
    return fm.Log(timestamp=stamp(ns), level=LEVELS[level], message=message, name=name).encode()
