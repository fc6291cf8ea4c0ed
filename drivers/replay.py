"""The replay cell: a recorded run's `log.mcap` played back as a cell, so a changed recipe can be
run against the same camera frames and driver states (`vfgrasp replay RUN_DIR --recipe NEW`).

Open loop: the recorded hand and arm states are reported as they were; commands are recorded
(to compare with the original run) but cannot change what the camera saw. That is exactly
right for perception-driven decisions up to the first point where the new recipe would have
acted differently (e.g. a squeeze that stops earlier); the summary says how far the replay is
faithful.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from drivers.cell import Cell, TruthSource, parse_safe_state
from vfgrasp_bt.core.camera_mount import CONFIG_KEY as CAMERA_KEY
from vfgrasp_bt.core.camera_mount import parse_camera_in_hand
from vfgrasp_bt.core.errors import CellConfigError, DeviceTimeout
from vfgrasp_bt.core.types import FINGERS, ArmMode, ArmState, FingerState, Frame, HandState, Intrinsics, Pose
from vfgrasp_bt.core.yamlsafe import check_keys

TOPICS = ("/camera/frame", "/camera/color", "/camera/depth/raw", "/hand/state", "/arm/state", "/force")
"""What a replay reads from a run log (docs/records.md): the frame's facts, the lossless colour
and depth images, and the driver states of each cycle."""


@dataclass
class Tick:
    time_s: float
    frame: Frame | None = None
    hand: HandState | None = None
    arm: ArmState | None = None
    force: dict[str, float] | None = None


def _hand(d: Mapping[str, Any]) -> HandState:
    return HandState({n: FingerState(float(f["closure"]), float(f.get("current_ma") or 0.0), bool(f.get("moving")),
                                     f.get("error"), f.get("temperature_c"))
                      for n, f in d["fingers"].items()}, float(d.get("timestamp_s") or 0.0))


def _arm(d: Mapping[str, Any]) -> ArmState:
    p = d["pose"]
    return ArmState(Pose(p["x_mm"], p["y_mm"], p["z_mm"], p.get("r_deg", 0.0)), ArmMode(d.get("mode", "idle")),
                    d.get("error"), float(d.get("timestamp_s") or 0.0))


# protobuf, as far as a replay needs it: the top-level fields of a message, named from its schema
def _varint(data: bytes, i: int) -> tuple[int, int]:
    shift = value = 0
    while True:
        b = data[i]
        i += 1
        value |= (b & 0x7F) << shift
        if b < 0x80:
            return value, i
        shift += 7


def _wire(data: bytes) -> Iterator[tuple[int, Any]]:
    """(field number, value) of each field: ints for varints, bytes for the rest."""
    i = 0
    while i < len(data):
        key, i = _varint(data, i)
        wire = key & 7
        if wire == 0:
            value, i = _varint(data, i)
        elif wire == 2:
            n, i = _varint(data, i)
            value, i = data[i:i + n], i + n
        elif wire in (1, 5):
            n = 8 if wire == 1 else 4
            value, i = data[i:i + n], i + n
        else:
            raise ValueError(f"protobuf wire type {wire} is not supported")
        yield key >> 3, value


def field_numbers(schema_data: bytes, message: str) -> dict[str, tuple[int, int]]:
    """Field name -> (number, descriptor type) of `message` (e.g. 'foxglove.CompressedImage') in a
    FileDescriptorSet."""
    for num, file in _wire(schema_data):
        if num != 1:
            continue
        package = next((v.decode() for n, v in _wire(file) if n == 2), "")
        for n, desc in _wire(file):
            if n != 4:
                continue
            name = next((v.decode() for m, v in _wire(desc) if m == 1), "")
            if f"{package}.{name}".lstrip(".") == message:
                fields = [dict(_wire(f)) for m, f in _wire(desc) if m == 2]
                return {f[1].decode(): (int(f[3]), int(f.get(5, 0))) for f in fields if 1 in f and 3 in f}
    raise ValueError(f"schema has no message {message}")


_SCALARS = {1: "<d", 2: "<f", 6: "<Q", 7: "<I", 15: "<i", 16: "<q"}  # double, float, (s)fixed32/64


def decode_fields(schema_name: str, schema_data: bytes, data: bytes) -> dict[str, Any]:
    """A protobuf message's top-level fields by name: numbers (a packed repeated field as a list),
    text, bytes (nested messages as their bytes; a field repeated unpacked keeps its last value)."""
    fields = {num: (name, kind) for name, (num, kind) in field_numbers(schema_data, schema_name).items()}
    out: dict[str, Any] = {}
    for n, v in _wire(data):
        if n not in fields:
            continue
        name, kind = fields[n]
        if kind in _SCALARS and isinstance(v, bytes):
            values = [x[0] for x in struct.iter_unpack(_SCALARS[kind], v)]  # packed when repeated
            v = values[0] if len(v) == struct.calcsize(_SCALARS[kind]) else values
        elif kind == 9:
            v = v.decode()
        out[name] = v
    return out


def load_ticks(log: Path) -> list[Tick]:
    """The recorded cycles that have a whole frame (facts, colour and depth), in order, each with
    the driver states of its cycle. A truncated or corrupted log raises CellConfigError."""
    try:
        return _load_ticks(log)
    except CellConfigError:
        raise
    except Exception as e:  # noqa: BLE001 - whatever a damaged file raises, refuse it in one line
        raise CellConfigError.at(str(log), f"truncated or corrupted run log ({type(e).__name__}: {e})") from None


def _load_ticks(log: Path) -> list[Tick]:
    from mcap.reader import make_reader

    facts: dict[int, dict[str, Any]] = {}  # by tick
    images: dict[str, dict[int, np.ndarray]] = {"/camera/color": {}, "/camera/depth/raw": {}}  # by log time
    frame_ns: dict[int, int] = {}
    states: dict[str, dict[int, Any]] = {"/hand/state": {}, "/arm/state": {}, "/force": {}}
    with open(log, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(topics=list(TOPICS)):
            topic = channel.topic
            if topic in images:
                png = decode_fields(schema.name, schema.data, message.data)["data"]
                img = cv2.imdecode(np.frombuffer(png, np.uint8),
                                   cv2.IMREAD_COLOR if topic == "/camera/color" else cv2.IMREAD_UNCHANGED)
                if img is None:
                    raise CellConfigError.at(str(log), f"a {topic} image at {message.log_time} ns does not decode")
                images[topic][message.log_time] = img
                continue
            data = json.loads(message.data)
            if topic == "/camera/frame":
                facts[int(data["tick"])] = data
                frame_ns[int(data["tick"])] = message.log_time
            else:
                states[topic].setdefault(int(data["tick"]), data)  # the first: a later one is the safe state's
    ticks = []
    for n in sorted(facts):
        d, ns = facts[n], frame_ns[n]
        colour, depth = images["/camera/color"].get(ns), images["/camera/depth/raw"].get(ns)
        if colour is None or depth is None:
            continue  # the run stopped before this frame's images were written
        intr = Intrinsics(int(d["width"]), int(d["height"]), float(d["fx"]), float(d["fy"]), float(d["ppx"]),
                          float(d["ppy"]), tuple(float(c) for c in d.get("coeffs", ())))
        t = float(d["cell_time_s"])
        hand, arm, force = (states[k].get(n) for k in ("/hand/state", "/arm/state", "/force"))
        measured = (force or {}).get("measured_n")
        ticks.append(Tick(t, Frame(colour, depth.astype(np.uint16), float(d["depth_scale_m"]), intr,
                                   float(d["timestamp_s"]), int(d["index"])),
                          _hand(hand) if hand else None, _arm(arm) if arm else None,
                          {k: float(v) for k, v in measured.items()} if measured else None))
    return ticks


class ReplayClock:
    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t


@dataclass
class ReplayMotion:
    target: Pose
    arm: ReplayArm
    cancelled: bool = False

    def done(self) -> bool:
        return self.cancelled or self.arm.pose().distance_mm(self.target) < 1.0

    def cancel(self) -> None:
        self.cancelled = True

    @property
    def error(self) -> str | None:
        return "cancelled" if self.cancelled else None


@dataclass
class ReplayDevices(TruthSource):
    ticks: list[Tick]
    clock: ReplayClock = field(default_factory=ReplayClock)
    i: int = -1
    hand_commands: list[tuple[float, dict[str, float]]] = field(default_factory=list)
    arm_commands: list[tuple[float, Pose]] = field(default_factory=list)

    def current(self) -> Tick:
        return self.ticks[max(0, self.i)]

    def ground_truth(self) -> dict[str, Any]:
        return {"replayed_frames": self.i + 1, "recorded_frames": len(self.ticks),
                "hand_commands": len(self.hand_commands), "arm_commands": len(self.arm_commands)}


class ReplayCamera:
    def __init__(self, dev: ReplayDevices):
        self.dev = dev

    @property
    def intrinsics(self) -> Intrinsics:
        return self.dev.current().frame.intrinsics  # type: ignore[union-attr]

    def start(self) -> None:
        pass

    def stop(self) -> None:
        pass

    def read(self, timeout_s: float) -> Frame:
        if self.dev.i + 1 >= len(self.dev.ticks):
            raise DeviceTimeout("camera", "the recording has ended")
        self.dev.i += 1
        tick = self.dev.current()
        self.dev.clock.t = tick.time_s
        return tick.frame  # type: ignore[return-value]


class ReplayHand:
    fingers = FINGERS

    def __init__(self, dev: ReplayDevices):
        self.dev = dev
        self.pending: dict[str, float] | None = None

    def connect(self) -> None: ...
    def close(self) -> None: ...
    def set_current_limit_ma(self, current_ma: float) -> None: ...
    def hold(self) -> None: ...
    def open(self) -> None: ...
    def relax(self) -> None: ...

    def command(self, closure: Mapping[str, float]) -> None:
        self.pending = dict(closure)

    def flush(self) -> None:
        if self.pending is not None:
            self.dev.hand_commands.append((self.dev.clock.now(), self.pending))
            self.pending = None

    def state(self) -> HandState:
        tick = self.dev.current()
        return tick.hand or HandState({f: FingerState(0.0) for f in self.fingers})


class ReplayArm:
    def __init__(self, dev: ReplayDevices):
        self.dev = dev

    def connect(self) -> None: ...
    def close(self) -> None: ...
    def stop(self) -> None: ...

    def move_to(self, pose: Pose, speed_mm_s: float, accel_mm_s2: float | None = None) -> ReplayMotion:
        self.dev.arm_commands.append((self.dev.clock.now(), pose))
        return ReplayMotion(pose, self)

    def pose(self) -> Pose:
        return self.state().pose

    def state(self) -> ArmState:
        tick = self.dev.current()
        return tick.arm or ArmState(Pose(0.0, 0.0, 0.0))


class ReplayForce:
    def __init__(self, dev: ReplayDevices):
        self.dev = dev

    def read(self) -> dict[str, float]:
        return dict(self.dev.current().force or dict.fromkeys(FINGERS, 0.0))


class ReplayFeeder:
    def request_object(self) -> None: ...
    def remove_object(self) -> None: ...


def make_replay_cell(config: Mapping[str, Any]) -> Cell:
    """`kind: replay`, `run: RUN_DIR` (a folder with log.mcap)."""
    file = str(config.get("_path", "<cell>"))
    problems = check_keys(config, ("kind", "cell", "run", "safe_state", "description"), file)
    if problems:
        raise CellConfigError(problems)
    run = Path(str(config.get("run", "")))
    log = run / "log.mcap"
    if not log.is_file():
        raise CellConfigError.at(file, f"no run log at {log} (is '{run}' a run folder?)", key="run")
    ticks = load_ticks(log)
    if not ticks:
        raise CellConfigError.at(str(log), "the run log holds no camera frames (recorded with --frames-every 0?)")
    dev = ReplayDevices(ticks)
    has_force = any(t.force is not None for t in ticks)
    resolved = dict(config)
    mount = _recorded_camera_mount(run)
    if mount is not None:
        resolved[CAMERA_KEY] = mount   # the recorded cell's camera mount: the same hand frame
    return Cell(str(config.get("cell", f"replay:{run.name}")), ReplayCamera(dev), ReplayHand(dev), ReplayArm(dev),
                dev.clock, ReplayForce(dev) if has_force else None, ReplayFeeder(), parse_safe_state(config),
                resolved, dev)


def _recorded_camera_mount(run: Path) -> Any:
    """The `camera_in_hand` the recorded run's cell had (its summary.json), if it had one."""
    try:
        summary = json.loads((run / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    mount = summary.get(CAMERA_KEY) if isinstance(summary, dict) else None
    return mount if parse_camera_in_hand(mount)[0] is not None else None
