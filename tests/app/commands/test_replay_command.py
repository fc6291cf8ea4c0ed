"""`vfgrasp replay`: a recorded run played back through its own recipe decides the same way."""

from __future__ import annotations

import json

from vfgrasp_bt.app import cli
from vfgrasp_bt.app.recipe.paths import trees_root


def test_replay_through_the_recorded_recipe(tmp_path, capsys):
    run_dir = tmp_path / "run"
    assert cli.main(["run", str(trees_root() / "examples/02_sequence.yaml"), "--cell", "mock",
                     "--run-dir", str(run_dir), "--quiet"]) == 0
    capsys.readouterr()
    code = cli.main(["replay", str(run_dir), "--run-dir", str(tmp_path / "replay"), "--quiet", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    report = json.loads(out)
    assert report["original"]["outcome"] == report["replay"]["outcome"] == "success"
    summary = json.loads((tmp_path / "replay/summary.json").read_text())
    assert summary["cell"].startswith("replay:")
    truth = summary["ground_truth"]
    assert truth["arm_commands"] == 2 and truth["replayed_frames"] <= truth["recorded_frames"]


def test_replay_of_a_folder_that_is_not_a_run(tmp_path, capsys):
    code = cli.main(["replay", str(tmp_path)])
    assert code == 1
    assert "not a run folder (no summary.json)" in capsys.readouterr().err


def test_a_recorded_recipe_with_unset_optional_parameters_replays(tmp_path, capsys):
    # the resolved recipe writes an unset optional pose (the lift's `to`) as null: it must load again
    run_dir = tmp_path / "run"
    cli.main(["run", str(trees_root() / "examples/06_retry_and_extends.yaml"), "--cell", "mock",
              "--run-dir", str(run_dir), "--quiet"])
    assert "to: null" in (run_dir / "recipe.resolved.yaml").read_text()
    capsys.readouterr()
    code = cli.main(["replay", str(run_dir), "--run-dir", str(tmp_path / "replay"), "--quiet", "--json"])
    out, err = capsys.readouterr()
    assert code in (0, 2), err
    report = json.loads(out)
    assert report["replay"]["outcome"] == report["original"]["outcome"], report


def recorded(tmp_path, capsys):
    run_dir = tmp_path / "run"
    assert cli.main(["run", str(trees_root() / "examples/02_sequence.yaml"), "--cell", "mock",
                     "--run-dir", str(run_dir), "--quiet"]) == 0
    capsys.readouterr()
    return run_dir


def refused(run_dir, tmp_path, capsys) -> str:
    code = cli.main(["replay", str(run_dir), "--run-dir", str(tmp_path / "replay")])
    out, err = capsys.readouterr()
    assert code == 1 and out == "" and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "replay").exists(), "refused before any work"
    return err


def test_a_truncated_or_corrupted_log_is_refused_in_one_line(tmp_path, capsys):
    run_dir = recorded(tmp_path, capsys)
    log = run_dir / "log.mcap"
    data = log.read_bytes()
    log.write_bytes(data[: len(data) // 2])
    assert "log.mcap truncated or corrupted run log" in refused(run_dir, tmp_path, capsys)
    log.write_bytes(data[:200] + bytes(len(data) - 200))
    assert "log.mcap truncated or corrupted run log" in refused(run_dir, tmp_path, capsys)


def test_an_invalid_summary_is_refused_in_one_line(tmp_path, capsys):
    run_dir = recorded(tmp_path, capsys)
    (run_dir / "summary.json").write_text("[1, 2]")
    assert "summary.json not a run summary" in refused(run_dir, tmp_path, capsys)
    (run_dir / "summary.json").write_text('{"outcome": "succ')
    assert "summary.json not a readable run summary" in refused(run_dir, tmp_path, capsys)
