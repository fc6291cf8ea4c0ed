"""`vfgrasp run`: exit codes, the run folder, JSON output, one-line errors for the user's mistakes."""

from __future__ import annotations

import json

from vfgrasp_bt.app import cli
from vfgrasp_bt.app.recipe.paths import trees_root


def test_run_an_example_on_the_mock_cell(tmp_path, capsys):
    run_dir = tmp_path / "run"
    code = cli.main(["run", str(trees_root() / "examples/02_sequence.yaml"), "--cell", "mock",
                     "--run-dir", str(run_dir), "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    summary = json.loads(out)
    assert summary["outcome"] == "success" and summary["cell"] == "mock"
    assert summary["recipe"] == "example-sequence" and len(summary["recipe_sha256"]) == 64
    assert [s["status"] for s in summary["stages"]] == ["success"] * 3
    assert "== example-sequence on mock: SUCCESS" in err, "a summary at the end"
    assert "move" in err, "stage-by-stage progress"
    for name in ("summary.json", "recipe.resolved.yaml", "events.jsonl", "log.mcap"):
        assert (run_dir / name).is_file()


def test_a_built_in_recipe_by_name(tmp_path, capsys):
    code = cli.main(["run", "examples/01_wait", "--cell", "mock", "--run-dir", str(tmp_path / "r"), "--quiet"])
    assert code == 0, capsys.readouterr().err


def test_a_recipe_by_name_from_a_root_of_ones_own(tmp_path, capsys, monkeypatch):
    lib = tmp_path / "lib"
    (lib / "subtrees").mkdir(parents=True)
    (lib / "subtrees" / "pause.yaml").write_text("subtree: pause\ntree: {wait: {duration_s: 0.1}}\n")
    (lib / "mine.yaml").write_text("recipe: mine\nextends: base/food.yaml\ntree:\n  sequence:\n    memory: true\n"
                                   "    children:\n      - include: subtrees/pause.yaml\n      - release: {}\n")
    args = ["run", "mine", "--cell", "mock", "--run-dir", str(tmp_path / "r"), "--quiet"]
    assert cli.main([*args, "--root", str(lib)]) == 0, capsys.readouterr().err
    monkeypatch.setenv("VFGRASP_TREES", str(lib))
    assert cli.main(args) == 0, capsys.readouterr().err
    monkeypatch.delenv("VFGRASP_TREES")
    assert cli.main(args) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: mine no such recipe file, nor a recipe of that name in ") and "trees/" in err


def test_a_failed_run_exits_2(tmp_path, capsys):
    recipe = tmp_path / "slow.yaml"
    recipe.write_text("recipe: slow\nversion: 1\ntree:\n  move: {to: {x_mm: 0, y_mm: 300, z_mm: 100}, "
                      "speed_mm_s: 5, timeout_s: 0.2}\n")
    code = cli.main(["run", str(recipe), "--cell", "mock", "--run-dir", str(tmp_path / "r"), "--quiet"])
    assert code == 2
    summary = json.loads((tmp_path / "r/summary.json").read_text())
    assert summary["failure_reason"] == "move: arm did not arrive within 0.2 s"


def test_a_wrong_recipe_exits_1_with_its_location(tmp_path, capsys):
    recipe = tmp_path / "bad.yaml"
    recipe.write_text("recipe: bad\nversion: 1\ntree:\n  wiat: {}\n")
    code = cli.main(["run", str(recipe), "--cell", "mock"])
    err = capsys.readouterr().err
    assert code == 1
    assert f"{recipe}:4:3" in err and "unknown behaviour 'wiat'" in err and "did you mean 'wait'" in err
    assert "Traceback" not in err


def test_sim_options_on_another_cell_are_refused(tmp_path, capsys):
    code = cli.main(["run", "examples/01_wait", "--cell", "mock", "--seed", "3"])
    err = capsys.readouterr().err
    assert code == 1 and "--object and --seed apply to the simulated cell only" in err


def test_an_unknown_cell_suggests_the_near_miss(capsys):
    code = cli.main(["run", "examples/01_wait", "--cell", "mokc"])
    err = capsys.readouterr().err
    assert code == 1 and "did you mean 'mock'" in err


def test_an_object_file_from_outside_the_package(tmp_path, capsys):
    assert cli.main(["sim", "generate", "baked_fragile", "--count", "1", "--out", str(tmp_path / "objs")]) == 0
    item = tmp_path / "objs" / "baked_fragile_s0_0.yaml"
    capsys.readouterr()
    code = cli.main(["run", "examples/01_wait", "--object", str(item), "--run-dir", str(tmp_path / "r"), "--quiet",
                     "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert json.loads(out)["ground_truth"]["object"] == "baked_fragile_s0_0"


def test_a_wrong_object_is_blamed_on_the_option_or_on_its_file(tmp_path, capsys):
    missing = tmp_path / "nothere.yaml"
    assert cli.main(["run", "examples/01_wait", "--object", str(missing)]) == 1
    assert f"error: --object {missing}: file not found" in capsys.readouterr().err
    assert cli.main(["run", "examples/01_wait", "--object", "tofo"]) == 1
    assert "error: --object tofo: no such object in the catalogue (did you mean 'tofu'?)" in capsys.readouterr().err
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: broken\nshape: bxo\n")
    assert cli.main(["run", "examples/01_wait", "--object", str(broken)]) == 1
    err = capsys.readouterr().err
    assert f"{broken}:2:8 shape must be one of" in err and "Traceback" not in err
