"""record: the run folder, summary.json, events.jsonl, the MCAP log and JSON conversion."""

from __future__ import annotations

import dataclasses
import datetime as dt
import enum
import errno
import json
import math
import os
import threading
from pathlib import Path

import cv2
import numpy as np
import pytest
from mcap.reader import make_reader

from drivers.mock import ManualClock, MockCamera
from drivers.replay import decode_fields
from vfgrasp_bt.app.record import (
    RecordError,
    RunRecord,
    claim_run_dir,
    create_run_dir,
    read_mcap_topics,
    safe_run_name,
    to_jsonable,
)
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
    rec.flush()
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
                                                      "summary.json"]  # no temporary file, no reserve left


def test_summary_is_replaced_atomically(tmp_path, monkeypatch):
    rec = RunRecord(tmp_path / "r")
    assert rec.write_summary({"outcome": "running"})
    steps: list[str] = []
    real_replace, real_fsync = os.replace, os.fsync

    def fsync(fd: int) -> None:
        steps.append("fsync")
        real_fsync(fd)

    def replace(src, dst) -> None:
        steps.append(f"replace {Path(src).name[:9]} -> {Path(dst).name}")
        assert json.loads(Path(src).read_text())["outcome"] == "success"  # whole before it is renamed
        assert json.loads(Path(dst).read_text())["outcome"] == "running"  # the old one until then
        real_replace(src, dst)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    assert rec.write_summary({"outcome": "success"})
    assert steps == ["fsync", "replace .summary. -> summary.json"]
    monkeypatch.undo()
    rec.close({"outcome": "success"})


def test_events_jsonl_written_per_line_and_logged(tmp_path):
    rec = RunRecord(tmp_path / "r", epoch_ns=0)
    rec.event({"time_s": 0.5, "stage": "close", "kind": "contact", "values": {"closure": np.float32(0.25)}})
    lines = (tmp_path / "r" / "events.jsonl").read_text().splitlines()  # flushed before close
    assert [json.loads(x) for x in lines] == [{"time_s": 0.5, "stage": "close", "kind": "contact",
                                               "values": {"closure": 0.25}}]
    rec.event({"time_s": 1.0, "stage": "lift", "kind": "failure", "message": "dropped"}, "warning")
    assert len((tmp_path / "r" / "events.jsonl").read_text().splitlines()) == 2
    rec.close({})
    with open(tmp_path / "r" / "log.mcap", "rb") as fh:
        logs = [(m.log_time, decode_fields(s.name, s.data, m.data))
                for s, _c, m in make_reader(fh).iter_messages(topics=["/events"])]
    assert [(t, f["name"], f["message"], f.get("level")) for t, f in logs] == [
        (500_000_000, "close", "contact:  (closure=0.25)", 2), (1_000_000_000, "lift", "failure: dropped", 3)]


def test_frames_on_foxglove_schemas(tmp_path):
    rec = RunRecord(tmp_path / "r", frames_every=1, epoch_ns=1_000_000_000_000)
    for i, f in enumerate(frames(3)):
        rec.frame(f, tick=i + 1)
    rec.event({"time_s": math.nan, "kind": "broken clock"})  # logged at the epoch rather than raising
    rec.close({"outcome": "success"})
    counts = read_mcap_topics(tmp_path / "r" / "log.mcap")
    assert counts == {"/camera/frame": 3, "/camera/color": 3, "/camera/depth": 3, "/camera/depth/raw": 3,
                      "/camera/calibration": 3, "/events": 1}
    with open(tmp_path / "r" / "log.mcap", "rb") as fh:
        msgs = {c.topic: (s, c, m) for s, c, m in make_reader(fh).iter_messages()}
    schema, channel, message = msgs["/camera/color"]
    assert (schema.name, schema.encoding, channel.message_encoding) == ("foxglove.CompressedImage", "protobuf",
                                                                        "protobuf")
    image = decode_fields(schema.name, schema.data, message.data)
    assert image["format"] == "png" and image["frame_id"] == "camera"
    assert cv2.imdecode(np.frombuffer(image["data"], np.uint8), cv2.IMREAD_COLOR).shape == (24, 32, 3)
    facts = json.loads(msgs["/camera/frame"][2].data)
    assert facts["index"] == 2 and facts["tick"] == 3 and facts["depth_scale_m"] == 1e-4
    assert msgs["/camera/frame"][2].log_time == msgs["/camera/color"][2].log_time == 1_000_300_000_000
    schema, _c, message = msgs["/camera/calibration"]
    calib = decode_fields(schema.name, schema.data, message.data)
    assert calib["width"] == 32 and calib["height"] == 24 and calib["distortion_model"] == "plumb_bob"
    i = f.intrinsics
    assert calib["K"] == [i.fx, 0.0, i.ppx, 0.0, i.fy, i.ppy, 0.0, 0.0, 1.0]


def test_depth_is_millimetres(tmp_path):
    f = frames(1)[0]
    depth = f.depth.copy()
    depth[0, :4] = [0, 1234, 65535, 5]  # no measurement, 123.4 mm, 6553.5 mm, 0.5 mm (rounds to even: 0)
    f = dataclasses.replace(f, depth=depth)
    rec = RunRecord(tmp_path / "r")
    rec.frame(f, tick=1)
    rec.close({})
    with open(tmp_path / "r" / "log.mcap", "rb") as fh:
        ((schema, _c, message),) = make_reader(fh).iter_messages(topics=["/camera/depth"])
    raw = decode_fields(schema.name, schema.data, message.data)
    assert schema.name == "foxglove.RawImage" and raw["encoding"] == "16UC1"
    assert (raw["width"], raw["height"], raw["step"]) == (32, 24, 64)
    mm = np.frombuffer(raw["data"], "<u2").reshape(24, 32)
    assert mm[0, :4].tolist() == [0, 123, 6554, 0]
    assert int(mm[5, 5]) == round(int(f.depth[5, 5]) * 0.1) == 250  # the mock's 0.25 m floor


@pytest.mark.parametrize(("every", "expected"), [(0, 0), (1, 5), (2, 3), (4, 2)])
def test_frames_every(tmp_path, every, expected):
    rec = RunRecord(tmp_path / "r", frames_every=every)
    for f in frames(5):
        rec.frame(f, tick=f.index + 1)
    rec.close({})
    counts = read_mcap_topics(tmp_path / "r" / "log.mcap")
    assert counts.get("/camera/color", 0) == expected
    assert counts.get("/camera/depth", 0) == expected


def test_close_twice(tmp_path):
    rec = RunRecord(tmp_path / "r")
    rec.publish("/tree", 0.0, {"tick": 1})
    rec.close({"outcome": "error"})
    assert rec.closed
    rec.close({"outcome": "error", "again": True})
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["again"] is True
    assert read_mcap_topics(tmp_path / "r" / "log.mcap") == {"/tree": 1}


def test_run_names_stay_inside_the_runs_folder():
    assert safe_run_name("x/../../../../somewhere") == "x_._._._._somewhere"
    assert safe_run_name("../..") == "run" and safe_run_name("") == "run"
    assert safe_run_name(".hidden") == "hidden" and safe_run_name("a\\b:c*d") == "a_b_c_d"
    assert safe_run_name("sausage-2.v1_x") == "sausage-2.v1_x"
    assert len(safe_run_name("a" * 300)) == 64


def test_run_folders_are_created_exclusively(tmp_path):
    now = dt.datetime(2026, 1, 2, 3, 4, 5)
    root = tmp_path / "runs"
    a = create_run_dir(root, "x/../../../../somewhere", now)
    assert a.parent == root and a.name == "20260102-030405-x_._._._._somewhere"
    made: list[Path] = []
    threads = [threading.Thread(target=lambda: made.append(create_run_dir(root, "same", now))) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(set(made)) == 8 and all(p.parent == root for p in made)
    assert sorted(p.name for p in made)[:2] == ["20260102-030405-same", "20260102-030405-same-2"]


def test_a_run_folder_that_cannot_be_made_or_holds_a_run(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(RecordError, match=r"cannot create the run folder under .*file/runs"):
        create_run_dir(tmp_path / "file" / "runs", "x")
    rec = RunRecord(claim_run_dir(tmp_path / "mine"))
    rec.close({})
    with pytest.raises(RecordError, match="already holds a run"):
        claim_run_dir(tmp_path / "mine")


def test_a_full_disk_is_noted_and_the_summary_still_written(tmp_path, monkeypatch):
    rec = RunRecord(tmp_path / "r")
    real = os.posix_fallocate

    def full(fd: int, offset: int, length: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "posix_fallocate", full)
    f = frames(1)[0]
    big = dataclasses.replace(f, color_bgr=np.random.default_rng(0).integers(0, 255, (480, 640, 3), np.uint8))
    rec.publish("/tree", 0.0, {"tick": 1})
    rec.check()
    for _ in range(4):  # past the journal's first reserve
        rec.frame(big, tick=1)
    rec._pool.submit(lambda: None).result()
    with pytest.raises(RecordError, match=r"^disk full: writing .*log.mcap: No space left on device$"):
        rec.check()
    assert not (tmp_path / "r" / ".reserve").exists(), "the reserve is given back"
    monkeypatch.setattr(os, "posix_fallocate", real)
    rec.close({"outcome": "record_error"})
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["record_error"].startswith("disk full: ")
    assert read_mcap_topics(tmp_path / "r" / "log.mcap")["/tree"] == 1, "the log keeps what it had"
