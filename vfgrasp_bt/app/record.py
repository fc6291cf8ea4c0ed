"""Run records: every run writes a folder that nothing is lost from.

    run_dir/
      recipe.resolved.yaml   the recipe as resolved (extends, includes, params)
      summary.json           outcome, failure reason, stages, decisions, ground truth, timings
      events.jsonl           every event as it happened (flushed per line: survives a crash)
      log.mcap               the sensor stream (frames as PNG, driver states, blackboard, tree
                             status) in MCAP, the robotics log format Foxglove opens
      images/                overlay PNGs at key events, plots

The MCAP file is closed properly on every path (the runner calls `close` in a finally block).
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from vfgrasp_bt.core.types import Frame

_JSON_SCHEMA = json.dumps({"type": "object"}).encode()
_IMAGE_SCHEMA = json.dumps({
    "title": "foxglove.CompressedImage", "type": "object",
    "properties": {"timestamp": {"type": "object"}, "frame_id": {"type": "string"},
                   "data": {"type": "string", "contentEncoding": "base64"},
                   "format": {"type": "string"}}}).encode()


MAX_PENDING_FRAMES = 8


def to_jsonable(value: Any, depth: int = 0) -> Any:
    """Dataclasses, enums, numpy values and mappings -> plain JSON; arrays are summarised."""
    if depth > 6:
        return repr(value)
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, np.generic):
        return to_jsonable(value.item(), depth + 1)
    if isinstance(value, np.ndarray):
        if value.size <= 16:
            return to_jsonable(value.tolist(), depth + 1)
        return {"array": list(value.shape), "dtype": str(value.dtype)}
    if isinstance(value, Frame):
        return {"index": value.index, "timestamp_s": value.timestamp_s, "shape": list(value.shape)}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_jsonable(getattr(value, f.name), depth + 1) for f in dataclasses.fields(value)}
    if isinstance(value, dict) or hasattr(value, "items"):
        return {str(k): to_jsonable(v, depth + 1) for k, v in value.items()}
    if isinstance(value, (list, tuple, set)):
        return [to_jsonable(v, depth + 1) for v in value]
    if isinstance(value, Path):
        return str(value)
    return repr(value)


def _ns(t_s: float) -> int:
    """Log time in integer ns; a non-finite time (a NaN from a broken clock) is logged at 0, not raised."""
    return max(0, round(t_s * 1e9)) if math.isfinite(t_s) else 0


class RunRecord:
    """Writes one run folder. `frames_every`: record every Nth camera frame into the MCAP (0: none)."""

    def __init__(self, run_dir: Path, frames_every: int = 1):
        self.dir = Path(run_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        (self.dir / "images").mkdir(exist_ok=True)
        self.frames_every = frames_every
        self._events = (self.dir / "events.jsonl").open("w", encoding="utf-8")
        self._mcap_file = (self.dir / "log.mcap").open("wb")
        from mcap.writer import Writer

        self._writer = Writer(self._mcap_file)
        self._writer.start(profile="", library="vfgrasp-bt")
        json_schema = self._writer.register_schema("vfgrasp.json", "jsonschema", _JSON_SCHEMA)
        img_schema = self._writer.register_schema("foxglove.CompressedImage", "jsonschema", _IMAGE_SCHEMA)
        self._channels: dict[str, int] = {}
        for topic in ("/tree", "/hand/state", "/arm/state", "/force", "/blackboard", "/events"):
            self._channels[topic] = self._writer.register_channel(topic, "json", json_schema)
        for topic in ("/camera/color", "/camera/depth"):
            self._channels[topic] = self._writer.register_channel(topic, "json", img_schema)
        self._seq = 0
        self._lock = threading.Lock()
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="vfgrasp-record")
        self._pending = threading.BoundedSemaphore(MAX_PENDING_FRAMES)
        self.frame_errors: list[str] = []
        self.closed = False
        self.images: list[str] = []

    def write_text(self, name: str, text: str) -> Path:
        p = self.dir / name
        p.write_text(text, encoding="utf-8")
        return p

    def message(self, topic: str, t_s: float, payload: Any) -> None:
        data = json.dumps(to_jsonable(payload), separators=(",", ":")).encode()
        with self._lock:
            self._seq += 1
            self._writer.add_message(self._channels[topic], _ns(t_s), data, _ns(t_s), self._seq)

    def frame(self, frame: Frame) -> None:
        """Queue a frame for the log; PNG encoding runs on a worker thread (cv2 releases the GIL),
        overlapping the next control cycle. At most `MAX_PENDING_FRAMES` wait, so memory is bounded."""
        if not self.frames_every or frame.index % self.frames_every:
            return
        if not (frame.color_bgr.flags.owndata and frame.depth.flags.owndata):
            frame = Frame(frame.color_bgr.copy(), frame.depth.copy(), frame.depth_scale_m, frame.intrinsics,
                          frame.timestamp_s, frame.index)  # a driver's buffer may be reused
        self._pending.acquire()
        future = self._pool.submit(self._write_frame, frame)
        future.add_done_callback(self._frame_done)

    def _frame_done(self, future: Future) -> None:
        self._pending.release()
        if future.exception() is not None:
            self.frame_errors.append(repr(future.exception()))

    def _write_frame(self, frame: Frame) -> None:
        import base64

        ts = {"sec": int(frame.timestamp_s), "nsec": int((frame.timestamp_s % 1) * 1e9)}
        ok_c, color = cv2.imencode(".png", frame.color_bgr, [cv2.IMWRITE_PNG_COMPRESSION, 1])
        ok_d, depth = cv2.imencode(".png", frame.depth, [cv2.IMWRITE_PNG_COMPRESSION, 1])
        if ok_c:
            self.message("/camera/color", frame.timestamp_s, {
                "timestamp": ts, "frame_id": f"camera:{frame.index}", "format": "png",
                "data": base64.b64encode(color.tobytes()).decode()})
        if ok_d:
            i = frame.intrinsics
            self.message("/camera/depth", frame.timestamp_s, {
                "timestamp": ts, "frame_id": f"camera:{frame.index}", "format": "png16",
                "depth_scale_m": frame.depth_scale_m,
                "intrinsics": [i.width, i.height, i.fx, i.fy, i.ppx, i.ppy],
                "data": base64.b64encode(depth.tobytes()).decode()})

    def event(self, payload: dict[str, Any]) -> None:
        if self.closed:
            raise RuntimeError(f"run record {self.dir} is closed; event {payload.get('kind')!r} not written")
        line = to_jsonable(payload)
        self._events.write(json.dumps(line) + "\n")
        self._events.flush()
        self.message("/events", float(payload.get("time_s", 0.0)), line)

    def image(self, name: str, bgr: np.ndarray) -> str:
        rel = f"images/{name}"
        cv2.imwrite(str(self.dir / rel), bgr)
        self.images.append(rel)
        return rel

    def close(self, summary: dict[str, Any]) -> Path:
        """Write summary.json (adding the image list to `summary`) and close the log; safe to call twice."""
        self._pool.shutdown(wait=True)
        if self.frame_errors:
            summary["record_frame_errors"] = self.frame_errors[:10]
        summary["images"] = list(self.images)
        summary["closed_at_unix_s"] = time.time()
        path = self.dir / "summary.json"
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(to_jsonable(summary), indent=2) + "\n", encoding="utf-8")
        tmp.replace(path)
        if not self.closed:
            self.closed = True
            try:
                self._writer.finish()
            finally:
                self._mcap_file.close()
                self._events.close()
        return path


def read_mcap_topics(path: Path) -> dict[str, int]:
    """Message count per topic of a run log (for tests and `vfgrasp` reports)."""
    from mcap.reader import make_reader

    counts: dict[str, int] = {}
    with open(path, "rb") as f:
        for _schema, channel, _message in make_reader(f).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return counts
