"""cli and the bench command: help, exit codes, one-line errors without tracebacks."""

from __future__ import annotations

import os
import pkgutil
import subprocess
import sys
import types
from pathlib import Path

import pytest

from vfgrasp_bt import __version__
from vfgrasp_bt.app import cli, commands
from vfgrasp_bt.app.commands import bench as bench_cmd
from vfgrasp_bt.core.errors import (
    DependencyNotInstalled,
    DeviceTimeout,
    Location,
    ParameterError,
    Problem,
    RecipeError,
)

REPO = Path(__file__).resolve().parents[2]


def command_names() -> list[str]:
    return sorted(i.name for i in pkgutil.iter_modules(commands.__path__) if not i.name.startswith("_"))


def test_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: vfgrasp")
    names = command_names()
    assert {"bench", "run"} <= set(names)
    for name in names:
        assert f"\n    {name} " in out, name


def test_no_command_prints_help_and_exits_1(capsys):
    assert cli.main([]) == cli.EXIT_USER == 1
    assert "COMMAND" in capsys.readouterr().out


def test_version(capsys):
    with pytest.raises(SystemExit):
        cli.main(["--version"])
    assert capsys.readouterr().out.strip() == f"vfgrasp-bt {__version__}"


@pytest.fixture
def fake_bench(monkeypatch):
    """A benchmark `fake` whose main does what the test puts in `calls['do']`."""
    calls: dict[str, object] = {}

    def main(argv: list[str]) -> int | None:
        calls["argv"] = argv
        action = calls.get("do")
        if isinstance(action, BaseException):
            raise action
        return action  # type: ignore[return-value]

    module = types.ModuleType("vfgrasp_bt.app.bench.fake")
    module.main = main  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "vfgrasp_bt.app.bench.fake", module)
    monkeypatch.setattr(bench_cmd, "available", lambda: ["fake"])
    return calls


def test_bench_passes_the_rest_of_the_arguments(fake_bench):
    fake_bench["do"] = 3
    assert cli.main(["bench", "fake", "--json", "--frames", "10"]) == 3
    assert fake_bench["argv"] == ["--json", "--frames", "10"]
    fake_bench["do"] = None
    assert cli.main(["bench", "fake"]) == 0


def test_bench_unknown_name_is_a_usage_error(fake_bench, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["bench", "nope"])
    assert e.value.code == 1, "a usage mistake is the user's: exit 1"
    assert "invalid choice: 'nope'" in capsys.readouterr().err


def test_bench_available_lists_modules():
    names = bench_cmd.available()
    assert names == sorted(names) and all(not n.startswith("_") for n in names)


def test_file_problem_is_one_line_per_problem_and_exit_1(fake_bench, capsys):
    fake_bench["do"] = RecipeError([
        Problem(Location("trees/sausage.yaml", 14, 9), "unknown parameter 'ifg5' (did you mean 'ifg4'?)",
                "pick/squeeze", "ifg5"),
        Problem(Location("trees/sub/prepare.yaml", 3, 5), "unknown tag 'mvoe' (did you mean 'move'?)"),
        Problem(Location("trees/sausage.yaml", 2, 1), "unknown top-level key 'limts'"),
    ])
    assert cli.main(["bench", "fake"]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.splitlines() == [
        "error: trees/sausage.yaml:2:1 unknown top-level key 'limts'",
        "error: trees/sausage.yaml:14:9 pick/squeeze: unknown parameter 'ifg5' (did you mean 'ifg4'?)",
        "error: trees/sub/prepare.yaml:3:5 unknown tag 'mvoe' (did you mean 'move'?)",
    ]
    assert "Traceback" not in captured.err


@pytest.mark.parametrize(("error", "code", "line"), [
    (ParameterError("speed_mm_s", "2000 mm/s is above the maximum 1000 mm/s"), 1,
     "error: speed_mm_s: 2000 mm/s is above the maximum 1000 mm/s"),
    (DeviceTimeout("camera", "no frame within 1 s"), 2, "device error: camera: no frame within 1 s"),
    (DependencyNotInstalled("pyrealsense2 is missing: pip install 'vfgrasp-bt[lab]'"), 2,
     "error: pyrealsense2 is missing: pip install 'vfgrasp-bt[lab]'"),
    (KeyboardInterrupt(), 2, "interrupted"),
])
def test_other_errors_and_exit_codes(fake_bench, capsys, error, code, line):
    fake_bench["do"] = error
    assert cli.main(["bench", "fake"]) == code
    err = capsys.readouterr().err
    assert err.splitlines() == [line]


def test_a_bug_is_not_hidden(fake_bench):
    fake_bench["do"] = ZeroDivisionError("bug")
    with pytest.raises(ZeroDivisionError):
        cli.main(["bench", "fake"])


def _vfgrasp(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.run([sys.executable, "-m", "vfgrasp_bt.app.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120, check=False)


def test_console_help_in_a_subprocess(tmp_path):
    r = _vfgrasp("--help", cwd=tmp_path)
    assert r.returncode == 0 and "bench" in r.stdout and "run" in r.stdout


def test_a_yaml_mistake_in_a_subprocess_is_one_line_without_traceback(tmp_path):
    (tmp_path / "bad.yaml").write_text("version: 1\ntree: [move\n", encoding="utf-8")
    r = _vfgrasp("run", "bad.yaml", "--cell", "mock", "--quiet", cwd=tmp_path)
    assert r.returncode == 1
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("error: bad.yaml:3:1 YAML syntax error: "), lines[0]
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "runs").exists()


def test_a_closed_pipe_is_not_a_traceback(monkeypatch):
    """`vfgrasp behaviours | head -1`: the reader leaving early is not an error."""
    import os

    r, w = os.pipe()
    os.close(r)  # the reader has gone: every write now fails with EPIPE
    out = os.fdopen(w, "w", buffering=1)
    monkeypatch.setattr("sys.stdout", out)
    try:
        assert cli.main(["behaviours"]) == 0
    finally:
        monkeypatch.undo()
        try:
            out.close()
        except OSError:
            pass
