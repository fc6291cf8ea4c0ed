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


def test_families_table_and_json(capsys):
    assert main(["sim", "families"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].split()[:2] == ["family", "shapes"]
    assert "soft_gels" in out and "rigid_cups" in out and "rigid" in out
    assert main(["sim", "families", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) >= 8 and all(r["sources"] for r in rows)
    gels = next(r for r in rows if r["name"] == "soft_gels")
    assert gels["young_pa"] == [1000.0, 10000.0] and not gels["rigid"]


def test_generate_writes_valid_files_and_the_same_bytes_again(tmp_path, capsys):
    assert main(["sim", "generate", "round_produce", "--count", "3", "--seed", "4", "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    assert "wrote 3 objects of the family 'round_produce' (seed 4)" in out
    names = sorted(p.name for p in (tmp_path / "a").iterdir())
    assert names == [f"round_produce_s4_{k}.yaml" for k in range(3)]
    assert main(["sim", "generate", "round_produce", "--count", "3", "--seed", "4", "--out", str(tmp_path / "b")]) == 0
    assert all((tmp_path / "a" / n).read_bytes() == (tmp_path / "b" / n).read_bytes() for n in names)
    capsys.readouterr()
    assert main(["sim", "objects", str(tmp_path / "a")]) == 0
    table = capsys.readouterr().out
    assert all(n.removesuffix(".yaml") in table for n in names) and "sausage" not in table


def test_generate_mistakes_are_one_line(tmp_path, capsys):
    assert main(["sim", "generate", "soft_gel", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "error: soft_gel no such product family (did you mean 'soft_gels'?)" in err and "Traceback" not in err
    try:
        main(["sim", "generate", "soft_gels", "--count", "0", "--out", str(tmp_path)])
    except SystemExit as e:
        assert e.code == 1
    err = capsys.readouterr().err
    assert err.splitlines()[-1] == "vfgrasp sim generate: error: argument --count: expected a whole number >= 1, got 0"
    assert not list(tmp_path.iterdir())


def test_objects_of_a_folder_with_a_broken_file_name_its_line(tmp_path, capsys):
    assert main(["sim", "generate", "soft_gels", "--count", "1", "--out", str(tmp_path)]) == 0
    (tmp_path / "broken.yaml").write_text("name: broken\nshape: box\nsize_mm: [10, 10, 10]\nmass_g: heavy\n")
    capsys.readouterr()
    assert main(["sim", "objects", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert f"{tmp_path / 'broken.yaml'}:4:9 'mass_g' must be a number (g), got 'heavy'" in err
    assert main(["sim", "objects", str(tmp_path / "nowhere")]) == 1
    assert f"{tmp_path / 'nowhere'} no such folder" in capsys.readouterr().err
