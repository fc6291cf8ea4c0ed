"""Run records: every run writes a folder that nothing is lost from.

    run_dir/
      recipe.resolved.yaml   the recipe as resolved (extends, includes, params)
      summary.json           outcome, failure reason, stages, decisions, cycle timing, ground truth;
                             written when the run starts (outcome "running") and replaced
                             atomically as it goes, so a crash leaves the last good version
      events.jsonl           every event as it happened (flushed per line: survives a crash)
      log.mcap               frames, transforms, driver states, forces, IfG, guards, blackboard,
                             tree status, cycle timing and events on Foxglove's schemas or
                             described JSON channels (docs/records.md); readable after every write,
                             SIGKILL included, and indexed when the run closes
      images/                overlay PNGs at key events, plots

The folder is named from the recipe's name reduced to letters, digits and `-_.` and created
exclusively (two runs started together never share one). A write that fails (a full disk, an
unwritable folder) does not raise into the control loop: the record notes it, `check()` raises
`RecordError` at the end of the cycle, and the runner takes the cell to its safe state. A reserve
file set aside when the run starts is given back then, so the final summary can still be written.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import enum
import errno
import json
import math
import os
import re
import threading
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from vfgrasp_bt.app import channels as ch
from vfgrasp_bt.app.channels import ChannelSpec, Publisher
from vfgrasp_bt.app.mcap_journal import McapJournal
from vfgrasp_bt.core.errors import VfgraspError
from vfgrasp_bt.core.types import Frame

MAX_PENDING_FRAMES = 8
RESERVE_BYTES = 1 << 20
"""Space set aside when the run starts and given back when a write fails, for the final summary."""
IMAGE_FORMATS = ("png", "jpeg")
_FULL = (errno.ENOSPC, errno.EDQUOT)


class RecordError(VfgraspError):
    """The run record cannot be written (a full disk, an unwritable run folder)."""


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


def dumps(payload: Any) -> bytes:
    return json.dumps(to_jsonable(payload), separators=(",", ":")).encode()


# the run folder ---------------------------------------------------------------------------------
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def safe_run_name(name: str) -> str:
    """A recipe name as a folder name: letters, digits and `-_.` only, no `..`, not hidden."""
    out = re.sub(r"\.{2,}", ".", _UNSAFE.sub("_", name)).strip("._-")
    return out[:64] or "run"


def create_run_dir(root: Path, name: str, now: _dt.datetime | None = None) -> Path:
    """A new folder `root/<time>-<name>` (`-2`, `-3`, ... when taken), created exclusively."""
    stamp = (now or _dt.datetime.now()).strftime("%Y%m%d-%H%M%S")
    base = f"{stamp}-{safe_run_name(name)}"
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise RecordError(f"cannot create the run folder under {root}: {e.strerror or e}") from None
    for n in range(1, 10_000):
        d = root / (base if n == 1 else f"{base}-{n}")
        try:
            d.mkdir()
        except FileExistsError:
            continue
        except OSError as e:
            raise RecordError(f"cannot create the run folder under {root}: {e.strerror or e}") from None
        return d
    raise RecordError(f"cannot create the run folder under {root}: {base} is taken 9999 times")


def claim_run_dir(path: Path) -> Path:
    """A folder the user named (`--run-dir`): created if missing, refused when it holds a run."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise RecordError(f"cannot create the run folder {path}: {e.strerror or e}") from None
    taken = [n for n in ("summary.json", "log.mcap") if (path / n).exists()]
    if taken:
        raise RecordError(f"the run folder {path} already holds a run ({', '.join(taken)}); choose another")
    return path


class JournalSink:
    """The publisher's sink into log.mcap. A failed write is reported to `on_error` once; later
    messages are dropped (the journal, valid as it is, keeps what it had)."""

    def __init__(self, journal: McapJournal, on_error: Any):
        self.journal = journal
        self.on_error = on_error
        self.failed = False
        self._schemas: dict[tuple[str, str, bytes], int] = {}
        self._channels: dict[str, int] = {}
        self._seq: dict[str, int] = {}

    def add_channel(self, spec: ChannelSpec) -> None:
        key = (spec.schema_name, spec.schema_encoding, spec.schema_data)
        if key not in self._schemas:
            self._schemas[key] = self.journal.register_schema(*key)
        self._channels[spec.topic] = self.journal.register_channel(spec.topic, spec.message_encoding,
                                                                   self._schemas[key])
        self._seq[spec.topic] = 0

    def write(self, messages: Sequence[tuple[str, int, bytes]]) -> None:
        if self.failed:
            return
        batch = []
        for topic, log_time_ns, data in messages:
            self._seq[topic] += 1
            batch.append((self._channels[topic], log_time_ns, data, log_time_ns, self._seq[topic]))
        try:
            self.journal.add_messages(batch)
        except OSError as e:
            self.failed = True
            self.on_error("log.mcap", e)

    def close(self) -> None:
        pass


class RunRecord:
    """Writes one run folder (see the module doc). `frames_every`: record every Nth camera frame
    (0: none); `image_format`: png (lossless, what a replay needs) or jpeg."""

    def __init__(self, run_dir: Path, frames_every: int = 1, image_format: str = "png",
                 epoch_ns: int | None = None):
        if image_format not in IMAGE_FORMATS:
            raise ValueError(f"image format must be one of {', '.join(IMAGE_FORMATS)}, got {image_format!r}")
        self.dir = Path(run_dir)
        self.frames_every = frames_every
        self.image_format = image_format
        self.epoch_ns = time.time_ns() if epoch_ns is None else epoch_ns
        self.failure: str | None = None
        self.frame_errors: list[str] = []
        self.images: list[str] = []
        self.queued_images = 0
        self.closed = False
        self._lock = threading.Lock()
        try:
            (self.dir / "images").mkdir(parents=True, exist_ok=True)
            self._reserve = self.dir / ".reserve"
            with open(self._reserve, "wb") as f:
                os.posix_fallocate(f.fileno(), 0, RESERVE_BYTES)
            self._events = (self.dir / "events.jsonl").open("w", encoding="utf-8")
            self.journal = McapJournal(self.dir / "log.mcap")
        except OSError as e:
            raise RecordError(self._why(f"cannot write the run folder {self.dir}", e)) from None
        self.publisher = Publisher(ch.channel_specs())
        self.sink = JournalSink(self.journal, self._failed)
        self.publisher.add_sink(self.sink)
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="vfgrasp-record")
        self._pending = threading.BoundedSemaphore(MAX_PENDING_FRAMES)

    # failures ------------------------------------------------------------------------------------
    @staticmethod
    def _why(what: str, e: OSError) -> str:
        if e.errno in _FULL:
            return f"disk full: {what}: {e.strerror or e}"
        return f"{what}: {e.strerror or e}"

    def _failed(self, what: str, e: OSError) -> None:
        with self._lock:
            if self.failure is None:
                self.failure = self._why(f"writing {self.dir / what}", e)
            self._reserve.unlink(missing_ok=True)  # room for the final summary

    def check(self) -> None:
        """Raise `RecordError` when a write has failed (on either thread)."""
        if self.failure is not None:
            raise RecordError(self.failure)

    def stamp_ns(self, t_s: float) -> int:
        """Log time of cell time `t_s`: the run's wall-clock epoch plus the cell time (ns)."""
        return self.epoch_ns + (round(t_s * 1e9) if math.isfinite(t_s) else 0)

    # files ---------------------------------------------------------------------------------------
    def _write_file(self, rel: str, data: bytes, sync: bool = False) -> bool:
        path = self.dir / rel
        try:
            with open(path, "wb") as f:
                f.write(data)
                if sync:
                    f.flush()
                    os.fsync(f.fileno())
        except OSError as e:
            path.unlink(missing_ok=True)
            self._failed(rel, e)
            return False
        return True

    def write_text(self, name: str, text: str) -> Path:
        self._write_file(name, text.encode())
        return self.dir / name

    def start(self, metadata: Mapping[str, str], attachments: list[tuple[str, str, bytes]]) -> None:
        """The metadata record and the attachments (resolved recipe, cell file), at the log's start."""
        try:
            self.journal.add_metadata("vfgrasp.run", {k: str(v) for k, v in metadata.items()})
            for name, media_type, data in attachments:
                self.journal.add_attachment(name, media_type, data, self.epoch_ns)
        except OSError as e:
            self._failed("log.mcap", e)

    def publish(self, topic: str, t_s: float, payload: Any) -> None:
        """A JSON channel's message at cell time `t_s`."""
        self.publisher.publish(topic, self.stamp_ns(t_s), dumps(payload))

    def frame(self, frame: Frame, tick: int, t_s: float | None = None) -> None:
        """Record a camera frame that arrived at cell time `t_s` (default: its own timestamp, which a
        real camera takes on its own clock): its facts now, its images encoded on a worker thread
        (cv2 releases the GIL), overlapping the next control cycle. At most `MAX_PENDING_FRAMES` wait."""
        if not self.frames_every or frame.index % self.frames_every:
            return
        t = frame.timestamp_s if t_s is None else t_s
        i = frame.intrinsics
        self.publish("/camera/frame", t, {
            "tick": tick, "cell_time_s": t, "index": frame.index, "timestamp_s": frame.timestamp_s,
            "depth_scale_m": frame.depth_scale_m, "width": i.width, "height": i.height, "fx": i.fx, "fy": i.fy,
            "ppx": i.ppx, "ppy": i.ppy, "coeffs": list(i.coeffs)})
        if not (frame.color_bgr.flags.owndata and frame.depth.flags.owndata):
            frame = Frame(frame.color_bgr.copy(), frame.depth.copy(), frame.depth_scale_m, frame.intrinsics,
                          frame.timestamp_s, frame.index)  # a driver's buffer may be reused
        self._pending.acquire()
        future = self._pool.submit(self._write_frame, frame, self.stamp_ns(t))
        future.add_done_callback(self._frame_done)

    def _frame_done(self, future: Future) -> None:
        self._pending.release()
        if future.exception() is not None:
            self.frame_errors.append(repr(future.exception()))

    def _write_frame(self, frame: Frame, ns: int) -> None:
        ext, params = ((".png", [cv2.IMWRITE_PNG_COMPRESSION, 1]) if self.image_format == "png"
                       else (".jpg", [cv2.IMWRITE_JPEG_QUALITY, 90]))
        ok_c, color = cv2.imencode(ext, frame.color_bgr, params)
        ok_d, depth = cv2.imencode(".png", frame.depth, [cv2.IMWRITE_PNG_COMPRESSION, 1])
        out = []
        if ok_c:
            out.append(("/camera/color", ns, ch.compressed_image(ns, color.tobytes(), self.image_format)))
        out.append(("/camera/depth", ns, ch.raw_depth_image(ns, frame)))
        if ok_d:
            out.append(("/camera/depth/raw", ns, ch.compressed_image(ns, depth.tobytes(), "png")))
        out.append(("/camera/calibration", ns, ch.calibration(ns, frame)))
        self.publisher.publish_many(out)

    def event(self, payload: dict[str, Any], level: str = "info") -> None:
        """An event: a line of events.jsonl and a Log message on /events."""
        if self.closed:
            raise RuntimeError(f"run record {self.dir} is closed; event {payload.get('kind')!r} not written")
        line = to_jsonable(payload)
        try:
            self._events.write(json.dumps(line) + "\n")
            self._events.flush()
        except OSError as e:
            self._failed("events.jsonl", e)
        values = ", ".join(f"{k}={v}" for k, v in line.get("values", {}).items()
                           if isinstance(v, (int, float, str, bool)) and len(str(v)) < 40)
        text = f"{line.get('kind')}: {line.get('message', '')}{f' ({values})' if values else ''}"
        ns = self.stamp_ns(float(payload.get("time_s", 0.0)))
        self.publisher.publish("/events", ns, ch.log_message(ns, str(line.get("stage", "")), text, level))

    def image(self, name: str, bgr: np.ndarray) -> str:
        """Queue a picture for `images/NAME`: encoded as PNG and written on the record's worker thread,
        so a key event's picture costs the control loop a copy, not an encode (~40 ms at 848x480).
        Returns its path in the run folder; `images` lists the pictures written."""
        rel = f"images/{name}"
        self.queued_images += 1
        if self.closed:
            self._write_image(rel, bgr)
        else:
            self._pool.submit(self._write_image, rel, bgr.copy())
        return rel

    def _write_image(self, rel: str, bgr: np.ndarray) -> None:
        ok, png = cv2.imencode(".png", bgr)
        if ok and self._write_file(rel, png.tobytes()):
            self.images.append(rel)

    def flush(self) -> None:
        """Wait until everything queued so far (frames, pictures, summaries) is written."""
        if not self.closed:
            self._pool.submit(lambda: None).result()

    # the summary ---------------------------------------------------------------------------------
    def write_summary(self, summary: dict[str, Any]) -> bool:
        """Replace summary.json atomically (a temporary file, fsync, rename): a reader, or a crash,
        only ever sees a whole version. Returns whether it was written."""
        data = (json.dumps(to_jsonable(summary), indent=2) + "\n").encode()
        tmp = f".summary.json.{threading.get_ident()}.tmp"
        if not self._write_file(tmp, data, sync=True):
            return False
        try:
            os.replace(self.dir / tmp, self.dir / "summary.json")
        except OSError as e:
            self._failed("summary.json", e)
            return False
        return True

    def update_summary(self, summary: dict[str, Any]) -> None:
        """Queue an interim summary (outcome "running"); written on the worker thread, in order."""
        if not self.closed:
            self._pool.submit(self.write_summary, summary)

    def close(self, summary: dict[str, Any]) -> Path:
        """Finish the log (indexed MCAP), write the final summary.json (adding the image list and
        any record problem to `summary`); safe to call twice."""
        self._pool.shutdown(wait=True)
        if not self.closed:
            self.closed = True
            self.publisher.remove_sink(self.sink)
            self._reserve.unlink(missing_ok=True)
            try:
                self._events.close()
            except OSError as e:
                self._failed("events.jsonl", e)
            kept = self.journal.close(compact=not self.sink.failed)
            if kept:
                summary["record_warnings"] = [kept]
        if self.frame_errors:
            summary["record_frame_errors"] = self.frame_errors[:10]
        if self.failure:
            summary["record_error"] = self.failure
        summary["images"] = list(self.images)
        summary["closed_at_unix_s"] = time.time()
        self.write_summary(summary)
        return self.dir / "summary.json"


def read_mcap_topics(path: Path) -> dict[str, int]:
    """Message count per topic of a run log (for tests and `vfgrasp` reports)."""
    from mcap.reader import make_reader

    counts: dict[str, int] = {}
    with open(path, "rb") as f:
        for _schema, channel, _message in make_reader(f).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return counts
