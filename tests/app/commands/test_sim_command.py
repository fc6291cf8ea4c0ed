"""`vfgrasp sim objects`, `vfgrasp sim snapshot`, `vfgrasp bench sim --json`."""

from __future__ import annotations

import json

import cv2

from vfgrasp_bt.app.cli import main


def test_objects_table(capsys):
    assert main(["sim", "objects"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].split()[:2] == ["name", "shape"]
    assert "tofu" in out and "rigid" in out
    assert main(["sim", "objects", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {r["name"] for r in rows} >= {"egg", "cream_puff"}


def test_snapshot_writes_colour_depth_and_segmentation(tmp_path, capsys):
    assert main(["sim", "snapshot", "egg", "--out", str(tmp_path)]) == 0
    color = cv2.imread(str(tmp_path / "egg_color.png"))
    labels = cv2.imread(str(tmp_path / "egg_labels.png"), cv2.IMREAD_UNCHANGED)
    depth16 = cv2.imread(str(tmp_path / "egg_depth16.png"), cv2.IMREAD_UNCHANGED)
    assert color.shape == (240, 424, 3) and depth16.dtype.name == "uint16"
    assert (labels == 3).sum() > 300 and (labels == 2).sum() > 300
    assert (tmp_path / "egg_depth.png").exists() and (tmp_path / "egg_segmentation.png").exists()
    truth = json.loads((tmp_path / "egg_truth.json").read_text())
    assert truth["object"] == "egg" and truth["object_present"]


def test_snapshot_unknown_object_is_a_user_error(tmp_path, capsys):
    assert main(["sim", "snapshot", "eg", "--out", str(tmp_path)]) == 1
    assert "no such object in the catalogue (did you mean 'egg'?)" in capsys.readouterr().err


def test_bench_sim_json(capsys):
    rc = main(["bench", "sim", "--json", "--objects", "egg", "--seconds", "1"])
    data = json.loads(capsys.readouterr().out)
    r = data["results"][0]
    assert r["object"] == "egg" and r["frames"] == 30 and r["sim_s"] > 0.9
    assert rc in (0, 2) and isinstance(r["meets_target"], bool)
