"""record: the run folder, summary.json, events.jsonl, the MCAP log and JSON conversion."""

from __future__ import annotations

import base64
import dataclasses
import enum
import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest
from mcap.reader import make_reader

from drivers.mock import ManualClock, MockCamera
from vfgrasp_bt.app.record import RunRecord, read_mcap_topics, to_jsonable
from vfgrasp_bt.core.types import ArmMode, ArmState, FingerState, HandState, Pose


class Colour(enum.Enum):
    RED = "red"


@dataclasses.dataclass(frozen=True)
class Nested:
    pose: Pose
    mode: ArmMode
    values: tuple[float, ...]


def frames(n: int, w: int = 32, h: int = 24):
    cam = MockCamera(ManualClock(), width=w, height=h, fps=10.0)
    cam.start()
    return [cam.read(1.0) for _ in range(n)]


def test_to_jsonable_plain_and_special_values():
    assert to_jsonable(None) is None
    assert to_jsonable(True) is True and to_jsonable(3) == 3 and to_jsonable("s") == "s"
    assert to_jsonable(1.5) == 1.5
    assert to_jsonable(math.nan) is None and to_jsonable(math.inf) is None and to_jsonable(-math.inf) is None
    assert to_jsonable(Colour.RED) == "red"
    assert to_jsonable(ArmMode.MOVING) == "moving"
    assert to_jsonable(np.float32(0.5)) == 0.5 and isinstance(to_jsonable(np.int64(7)), int)
    assert to_jsonable(np.float64("nan")) is None
    assert to_jsonable(np.bool_(True)) is True
    assert to_jsonable(Path("runs/x")) == "runs/x"
    assert to_jsonable({1: {2, 3}}) == {"1": [2, 3]}
    assert to_jsonable(object).startswith("<class")


def test_to_jsonable_arrays():
    assert to_jsonable(np.array([[1, 2], [3, 4]], np.uint8)) == [[1, 2], [3, 4]]
    assert to_jsonable(np.array([1.0, np.nan])) == [1.0, None]
    assert to_jsonable(np.zeros((100, 3), np.float32)) == {"array": [100, 3], "dtype": "float32"}


def test_to_jsonable_dataclasses_and_frames():
    n = Nested(Pose(1.0, 2.0, 3.0), ArmMode.IDLE, (0.5, math.nan))
    assert to_jsonable(n) == {"pose": {"x_mm": 1.0, "y_mm": 2.0, "z_mm": 3.0, "r_deg": 0.0}, "mode": "idle",
                              "values": [0.5, None]}
    hs = HandState({"left": FingerState(0.25, 40.0)}, 1.0)
    assert to_jsonable(hs) == {"fingers": {"left": {"closure": 0.25, "current_ma": 40.0, "moving": False,
                                                    "error": None, "temperature_c": None}}, "timestamp_s": 1.0}
    f = frames(1)[0]
    assert to_jsonable(f) == {"index": 0, "timestamp_s": pytest.approx(0.1), "shape": [24, 32]}
    json.dumps(to_jsonable({"frame": f, "state": ArmState(Pose(0, 0, 0))}))  # serialisable


def test_to_jsonable_depth_limit():
    deep: list = []
    cur = deep
    for _ in range(20):
        nxt: list = []
        cur.append(nxt)
        cur = nxt
    out, levels = to_jsonable(deep), 0
    while isinstance(out, list):
        out, levels = out[0], levels + 1
    assert levels == 7 and isinstance(out, str)  # deeper values are summarised by repr
    json.dumps(to_jsonable(deep))


def test_run_folder_layout_and_summary(tmp_path):
    run = tmp_path / "runs" / "r1"
    rec = RunRecord(run)
    assert run.is_dir() and (run / "images").is_dir()
    rec.write_text("recipe.resolved.yaml", "tree: {}\n")
    rel = rec.image("001_contact.png", np.zeros((8, 8, 3), np.uint8))
    assert rel == "images/001_contact.png" and (run / rel).stat().st_size > 0
    summary = {"outcome": "success", "pose": Pose(1, 2, 3), "ratio": math.nan}
    path = rec.close(summary)
    assert path == run / "summary.json"
    data = json.loads(path.read_text())
    assert data["outcome"] == "success"
    assert data["pose"] == {"x_mm": 1.0, "y_mm": 2.0, "z_mm": 3.0, "r_deg": 0.0}
    assert data["ratio"] is None
    assert data["images"] == ["images/001_contact.png"]
    assert isinstance(data["closed_at_unix_s"], float)
    assert sorted(p.name for p in run.iterdir()) == ["events.jsonl", "images", "log.mcap", "recipe.resolved.yaml",
                                                      "summary.json"]
    assert not list(run.glob("*.tmp"))  # written to a temporary file, then renamed


def test_summary_is_replaced_atomically(tmp_path, monkeypatch):
    rec = RunRecord(tmp_path / "r")
    rec.close({"outcome": "failure"})
    replaced: list[tuple[str, str]] = []
    orig = Path.replace

    def spy(self: Path, target: Path) -> Path:
        replaced.append((self.name, Path(target).name))
        assert json.loads(self.read_text())["outcome"] == "success"  # complete before it is renamed
        assert json.loads((tmp_path / "r" / "summary.json").read_text())["outcome"] == "failure"
        return orig(self, target)

    monkeypatch.setattr(Path, "replace", spy)
    rec.close({"outcome": "success"})
    assert replaced == [("summary.json.tmp", "summary.json")]


def test_events_jsonl_written_per_line(tmp_path):
    rec = RunRecord(tmp_path / "r")
    rec.event({"time_s": 0.5, "stage": "close", "kind": "contact", "values": {"closure": np.float32(0.25)}})
    lines = (tmp_path / "r" / "events.jsonl").read_text().splitlines()  # flushed before close
    assert [json.loads(x) for x in lines] == [{"time_s": 0.5, "stage": "close", "kind": "contact",
                                               "values": {"closure": 0.25}}]
    rec.event({"time_s": 1.0, "stage": "lift", "kind": "failure", "message": "dropped"})
    assert len((tmp_path / "r" / "events.jsonl").read_text().splitlines()) == 2
    rec.close({})


def test_mcap_readable_with_topics(tmp_path):
    rec = RunRecord(tmp_path / "r", frames_every=1)
    for f in frames(3):
        rec.frame(f)
        rec.message("/hand/state", f.timestamp_s, HandState({"left": FingerState(0.1)}))
        rec.message("/tree", f.timestamp_s, {"tick": f.index})
    rec.event({"time_s": 0.2, "kind": "x"})
    rec.event({"time_s": math.nan, "kind": "broken clock"})  # logged at 0 rather than raising
    rec.close({"outcome": "success"})
    counts = read_mcap_topics(tmp_path / "r" / "log.mcap")
    assert counts == {"/camera/color": 3, "/camera/depth": 3, "/hand/state": 3, "/tree": 3, "/events": 2}
    with open(tmp_path / "r" / "log.mcap", "rb") as fh:
        msgs = list(make_reader(fh).iter_messages(topics=["/camera/depth"]))
    _, channel, message = msgs[0]
    body = json.loads(message.data)
    assert channel.message_encoding == "json" and body["format"] == "png16"
    assert body["frame_id"] == "camera:0" and body["depth_scale_m"] == 1e-4
    assert message.log_time == 100_000_000
    depth = cv2.imdecode(np.frombuffer(base64.b64decode(body["data"]), np.uint8), cv2.IMREAD_UNCHANGED)
    assert depth.dtype == np.uint16 and depth.shape == (24, 32) and int(depth[0, 0]) == 2500


@pytest.mark.parametrize(("every", "expected"), [(0, 0), (1, 5), (2, 3), (4, 2)])
def test_frames_every(tmp_path, every, expected):
    rec = RunRecord(tmp_path / "r", frames_every=every)
    for f in frames(5):
        rec.frame(f)
    rec.close({})
    counts = read_mcap_topics(tmp_path / "r" / "log.mcap")
    assert counts.get("/camera/color", 0) == expected
    assert counts.get("/camera/depth", 0) == expected


def test_close_twice(tmp_path):
    rec = RunRecord(tmp_path / "r")
    rec.message("/tree", 0.0, {"tick": 1})
    rec.close({"outcome": "error"})
    assert rec.closed
    rec.close({"outcome": "error", "again": True})
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["again"] is True
    assert read_mcap_topics(tmp_path / "r" / "log.mcap") == {"/tree": 1}
