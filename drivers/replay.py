"""The replay cell: a recorded run's `log.mcap` played back as a cell, so a changed recipe can be
run against the same camera frames and driver states (`vfgrasp replay RUN_DIR --recipe NEW`).

Open loop: the recorded hand and arm states are reported as they were; commands are recorded
(to compare with the original run) but cannot change what the camera saw. That is exactly
right for perception-driven decisions up to the first point where the new recipe would have
acted differently (e.g. a squeeze that stops earlier); the summary says how far the replay is
faithful.
"""

from __future__ import annotations

import base64
import json
from collections.abc import Mapping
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


def load_ticks(log: Path) -> list[Tick]:
    """Group a run log's messages by cell time into ticks (frame + states)."""
    from mcap.reader import make_reader

    by_time: dict[int, Tick] = {}
    colour: dict[int, np.ndarray] = {}
    with open(log, "rb") as f:
        for _schema, channel, message in make_reader(f).iter_messages():
            topic = channel.topic
            if topic not in ("/camera/color", "/camera/depth", "/hand/state", "/arm/state", "/force"):
                continue
            tick = by_time.setdefault(message.log_time, Tick(message.log_time / 1e9))
            data = json.loads(message.data)
            if data is None:
                continue
            if topic == "/camera/color":
                raw = np.frombuffer(base64.b64decode(data["data"]), np.uint8)
                colour[message.log_time] = cv2.imdecode(raw, cv2.IMREAD_COLOR)
            elif topic == "/camera/depth":
                raw = np.frombuffer(base64.b64decode(data["data"]), np.uint8)
                depth = cv2.imdecode(raw, cv2.IMREAD_UNCHANGED)
                w, h, fx, fy, ppx, ppy = data["intrinsics"]
                index = int(str(data["frame_id"]).rpartition(":")[2])
                img = colour.get(message.log_time)
                if img is not None:
                    tick.frame = Frame(img, depth.astype(np.uint16), float(data["depth_scale_m"]),
                                       Intrinsics(int(w), int(h), fx, fy, ppx, ppy), tick.time_s, index)
            elif topic == "/hand/state":
                tick.hand = _hand(data)
            elif topic == "/arm/state":
                tick.arm = _arm(data)
            else:
                tick.force = {k: float(v) for k, v in data.items()}
    return [by_time[t] for t in sorted(by_time) if by_time[t].frame is not None]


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
