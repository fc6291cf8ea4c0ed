"""`vfgrasp run`: exit codes, the run folder, JSON output, one-line errors for the user's mistakes."""

from __future__ import annotations

import json
import subprocess

import pytest

from drivers.cell import CELLS_DIR
from vfgrasp_bt.app import cli
from vfgrasp_bt.app.commands.run import cell_config_for
from vfgrasp_bt.app.recipe.loader import load_recipe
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
    def args(run: str) -> list[str]:
        return ["run", "mine", "--cell", "mock", "--run-dir", str(tmp_path / run), "--quiet"]

    assert cli.main([*args("a"), "--root", str(lib)]) == 0, capsys.readouterr().err
    monkeypatch.setenv("VFGRASP_TREES", str(lib))
    assert cli.main(args("b")) == 0, capsys.readouterr().err
    monkeypatch.delenv("VFGRASP_TREES")
    assert cli.main(args("c")) == 1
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


def test_a_hostile_recipe_name_is_refused_before_any_folder_is_made(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    recipe = tmp_path / "evil.yaml"
    recipe.write_text('recipe: "x/../../../../somewhere"\nversion: 1\ntree:\n  wait: {duration_s: 0.1}\n')
    assert cli.main(["run", str(recipe), "--cell", "mock", "--quiet"]) == 1
    err = capsys.readouterr().err
    assert err == ("error: evil.yaml:1:9 recipe name 'x/../../../../somewhere' contains a path separator "
                   "(it names the run folder)\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["evil.yaml"]


def test_an_unwritable_run_root_is_one_line_and_exit_2(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "runs").write_text("a file where the runs folder should be")
    assert cli.main(["run", "examples/01_wait", "--cell", "mock"]) == 2
    out, err = capsys.readouterr()
    assert err == "error: cannot create the run folder under runs: File exists\n" and out == ""


def mount_tmpfs(path, options: str) -> bool:
    path.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)], capture_output=True)
    return done.returncode == 0


@pytest.fixture
def small_disk(tmp_path):
    disk = tmp_path / "disk"
    if not mount_tmpfs(disk, "size=3m"):
        pytest.skip("cannot mount a tmpfs here (the record tests inject ENOSPC instead)")
    yield disk
    subprocess.run(["umount", str(disk)], check=True)


def test_a_full_disk_stops_the_run_safely_with_one_line(small_disk, tmp_path, capsys):
    recipe = tmp_path / "long.yaml"
    recipe.write_text("recipe: long\nversion: 1\ntree:\n  move: {to: {x_mm: 0, y_mm: 300, z_mm: 100}, "
                      "speed_mm_s: 1}\n")
    run_dir = small_disk / "run"
    code = cli.main(["run", str(recipe), "--cell", "mock", "--run-dir", str(run_dir), "--quiet"])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.startswith("error: disk full: writing ") and err.endswith("No space left on device\n")
    assert len(err.splitlines()) == 1
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["outcome"] == "record_error" and summary["failure_reason"].startswith("disk full: ")
    assert summary["safe_state"]["applied"] is True


def test_a_read_only_run_root_is_one_line_and_exit_2(tmp_path, capsys):
    ro = tmp_path / "ro"
    if not mount_tmpfs(ro, "size=1m,ro"):
        pytest.skip("cannot mount a tmpfs here")
    try:
        assert cli.main(["run", "examples/01_wait", "--cell", "mock", "--run-dir", str(ro / "r")]) == 2
        err = capsys.readouterr().err
        assert err == f"error: cannot create the run folder {ro / 'r'}: Read-only file system\n"
    finally:
        subprocess.run(["umount", str(ro)], check=True)


def test_a_failure_is_said_once_summary_on_stdout_progress_on_stderr(tmp_path, capsys):
    recipe = tmp_path / "slow.yaml"
    recipe.write_text("recipe: slow\nversion: 1\ntree:\n  move: {to: {x_mm: 0, y_mm: 300, z_mm: 100}, "
                      "speed_mm_s: 5, timeout_s: 0.2}\n")
    assert cli.main(["run", str(recipe), "--cell", "mock", "--run-dir", str(tmp_path / "r")]) == 2
    out, err = capsys.readouterr()
    assert (out + err).count("arm did not arrive within 0.2 s") == 1
    assert out.startswith("== slow on mock: FAILURE (move: arm did not arrive within 0.2 s)")
    assert "running slow on cell mock" in err and "==" not in err
    assert cli.main(["-q", "run", str(recipe), "--cell", "mock", "--run-dir", str(tmp_path / "q")]) == 2
    out, err = capsys.readouterr()
    assert out.startswith("== slow on mock: FAILURE") and err == ""


def test_quiet_still_says_a_device_error_and_a_failed_safe_state(tmp_path, capsys):
    from vfgrasp_bt.app.commands.run import report
    from vfgrasp_bt.app.runner import RunResult

    summary = {"safe_state": {"problems": ["could not hold the hand: no answer"]}}
    report(RunResult("device_error", "hand/left: overload", tmp_path, summary), quiet=True, as_json=False)
    out, err = capsys.readouterr()
    assert out == "" and err == ("device error: hand/left: overload\n"
                                 "safe state FAILED: could not hold the hand: no answer\n")
    report(RunResult("failure", "move: late", tmp_path, {"safe_state": {"problems": []}}), quiet=True,
           as_json=False)
    assert capsys.readouterr() == ("", "")


def test_verbose_keeps_other_libraries_quiet(tmp_path, capsys):
    import logging

    assert cli.main(["-v", "run", "examples/01_wait", "--cell", "mock", "--run-dir", str(tmp_path / "r")]) == 0
    assert logging.getLogger("vfgrasp").getEffectiveLevel() == logging.DEBUG
    assert logging.getLogger("drivers.cell").getEffectiveLevel() == logging.DEBUG
    for noisy in ("matplotlib", "matplotlib.font_manager", "pydot", "PIL"):
        assert logging.getLogger(noisy).getEffectiveLevel() == logging.WARNING
    logging.getLogger("matplotlib").debug("font cache noise")
    assert "font cache noise" not in capsys.readouterr().err


@pytest.mark.parametrize(("argv", "expected"), [
    (["--timeout-s", "nan"], "error: --timeout-s nan: must be a finite number of seconds above 0"),
    (["--timeout-s", "inf"], "error: --timeout-s inf: must be a finite number of seconds above 0"),
    (["--timeout-s", "0"], "error: --timeout-s 0: must be a finite number of seconds above 0"),
    (["--seed", "-1"], "error: --seed -1: must be >= 0"),
    (["--frames-every", "-2"], "error: --frames-every -2: must be >= 0 (0: no frames)"),
])
def test_an_option_value_that_cannot_mean_what_it_says_is_blamed_on_the_option(argv, expected, capsys):
    assert cli.main(["run", "examples/01_wait", *argv]) == 1
    err = capsys.readouterr().err
    assert err.strip() == expected


def test_a_wrong_object_sim_is_blamed_on_the_recipe(write, capsys):
    recipe = write("trees/r.yaml", "recipe: r\nobject: {sim: tofo}\ntree: {wait: {duration_s: 0.1}}\n")
    assert cli.main(["run", str(recipe)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {recipe}:2:15 object.sim 'tofo': no such object in the catalogue "
                          "(did you mean 'tofu'?)")


def cell_file(write, name: str, extra: str) -> str:
    return str(write(name, f"extends: {CELLS_DIR / 'sim.yaml'}\n{extra}"))


def test_which_object_is_placed_and_why(write):
    recipe = load_recipe(write("trees/r.yaml", "recipe: r\nobject: {sim: tofu}\ntree: {wait: {}}\n"))
    plain = load_recipe(write("trees/p.yaml", "recipe: p\ntree: {wait: {}}\n"))
    own = cell_file(write, "own.yaml", "object: egg\n")
    other = cell_file(write, "other.yaml", "seed: 3\n")

    def chosen(cell: str, rec, flag: str | None = None) -> tuple[str, str]:
        config = cell_config_for(cell, rec, flag, None)
        return config["object"], config["_object_from"]

    assert chosen(own, recipe, "strawberry") == ("strawberry", "--object")
    obj, why = chosen(own, recipe)
    assert obj == "egg" and why.startswith(f"the cell file's object: at {own}:2:9")
    obj, why = chosen(other, recipe)
    assert obj == "tofu" and why.startswith("the recipe's object.sim at ") and why.endswith("r.yaml:2:15")
    obj, why = chosen("sim", plain)
    assert obj == "sausage" and why.startswith("the default of the cell file ") and why.endswith("sim.yaml:8:9")


def test_the_progress_output_says_which_object_and_why(write, tmp_path, capsys):
    own = cell_file(write, "own.yaml", "object: egg\n")
    code = cli.main(["run", "examples/01_wait", "--cell", own, "--run-dir", str(tmp_path / "r")])
    err = capsys.readouterr().err
    assert code == 0, err
    assert err.splitlines()[0] == (f"placing egg (the cell file's object: at {own}:2:9, which comes before the "
                                   "recipe's object.sim)")
