"""Results and resume: rows appended as cases end; a sweep killed half-way (SIGKILL, in the middle of
writing a row) and started again ends with every case's row exactly once."""

from __future__ import annotations

import json
import os
import pickle
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from vfgrasp_bt.app.sweep.cases import cases, columns
from vfgrasp_bt.app.sweep.results import Results, ResultsFileError, read_results, run_sweep

from .study_fixture import fake_run, make_study

ROOT = Path(__file__).resolve().parents[3]

# the sweep process: runs the pickled cases with a cheap case function and kills itself (SIGKILL) while
# writing the row of case `kill_at`, leaving half of that line in results.jsonl
DYING = textwrap.dedent("""
    import os, pickle, signal, sys
    from pathlib import Path
    from vfgrasp_bt.app.sweep import results as R

    all_cases, columns, out, kill_at = pickle.loads(Path(sys.argv[1]).read_bytes())

    def cheap(case):
        p = dict(case.params)
        return {"params": p, "item": case.item_label, "seed": case.seed, "success": p["squeeze_speed"] < 0.04}

    class Dying(R.Results):
        written = 0

        def append(self, row):
            if self.written == kill_at:
                with self.jsonl.open("a") as f:
                    line = R.json.dumps(row)
                    f.write(line[: len(line) // 2])
                os.kill(os.getpid(), signal.SIGKILL)
            super().append(row)
            self.written += 1

    R.run_sweep(all_cases, Dying(Path(out), columns), workers=1, fn=cheap)
""")


def test_a_killed_sweep_resumes_with_every_case_once(tmp_path):
    study = make_study(seeds=10, samples=5)  # 2 grid values x 5 draws x 2 items x 10 seeds
    all_cases = cases(study)
    assert len(all_cases) == 200
    out = tmp_path / "sweep"
    job = tmp_path / "job.pkl"
    job.write_bytes(pickle.dumps((all_cases, columns(study), str(out), 100)))
    done = subprocess.run([sys.executable, "-c", DYING, str(job)], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == -signal.SIGKILL, done.stderr
    text = (out / "results.jsonl").read_text()
    assert text.count("\n") == 100 and not text.endswith("\n"), "the kill should leave half a row"

    ran = []

    def counted(case):
        ran.append(case.id)
        return fake_run(case)

    result = run_sweep(all_cases, Results(out, columns(study)), workers=1, fn=counted)
    assert ran == [c.id for c in all_cases[100:]]
    assert (result.resumed, result.ran, result.foreign) == (100, 100, 0)
    rows = read_results(out / "results.jsonl")
    assert len(rows) == 200 and len({r["id"] for r in rows}) == 200
    assert {r["id"] for r in rows} == {c.id for c in all_cases}
    assert [r["id"] for r in result.rows] == [c.id for c in all_cases]
    table = (out / "results.csv").read_text().splitlines()
    assert len(table) == 201 and table[0].startswith("id,squeeze_thresholds.ifg3,squeeze_speed,")

    again = run_sweep(all_cases, Results(out, columns(study)), workers=1, fn=counted)
    assert (again.resumed, again.ran) == (200, 0) and len(ran) == 100


def test_rows_go_to_the_file_as_cases_end_in_any_order_of_workers(tmp_path):
    study = make_study(seeds=1, samples=2)
    all_cases = cases(study)
    seen = []
    result = run_sweep(all_cases, Results(tmp_path, columns(study)), workers=2, fn=fake_run,
                       on_row=lambda case, row, k: seen.append((k, case.id == row["id"])))
    assert [k for k, _ in seen] == list(range(1, len(all_cases) + 1)) and all(ok for _, ok in seen)
    assert result.rows == [fake_run(c) for c in all_cases]


def write(path: Path, text: bytes) -> Path:
    path.write_bytes(text)
    return path


def test_a_torn_last_line_is_cut_off(tmp_path):
    p = write(tmp_path / "r.jsonl", b'{"id": "a"}\n{"id": "b"}\n{"id": "c", "par')
    assert [r["id"] for r in read_results(p)] == ["a", "b"]
    assert p.read_bytes() == b'{"id": "a"}\n{"id": "b"}\n'


def test_a_whole_last_row_without_its_newline_is_kept_and_ended(tmp_path):
    p = write(tmp_path / "r.jsonl", b'{"id": "a"}\n{"id": "b"}')
    assert [r["id"] for r in read_results(p)] == ["a", "b"]
    assert p.read_bytes() == b'{"id": "a"}\n{"id": "b"}\n'


def test_a_broken_line_before_the_last_is_an_error(tmp_path):
    p = write(tmp_path / "r.jsonl", b'{"id": "a"}\nnot json\n{"id": "c"}\n')
    with pytest.raises(ResultsFileError) as e:
        read_results(p)
    assert str(e.value) == (f"{p}:2:1 not a JSON row with an 'id' (not a sweep's results, or edited): move the "
                            "file away to start afresh")


def test_rows_of_another_spec_are_counted_and_left_out(tmp_path):
    study = make_study(seeds=1, samples=1)
    all_cases = cases(study)
    (tmp_path / "results.jsonl").write_text(json.dumps({"id": "someone-else", "params": {}}) + "\n")
    result = run_sweep(all_cases, Results(tmp_path, columns(study)), workers=1, fn=fake_run)
    assert (result.foreign, result.ran, len(result.rows)) == (1, len(all_cases), len(all_cases))


def test_appending_syncs_each_row(tmp_path, monkeypatch):
    synced = []
    monkeypatch.setattr(os, "fsync", lambda fd: synced.append(fd))
    Results(tmp_path, ("id",)).append({"id": "a", "params": {}})
    assert len(synced) == 1 and (tmp_path / "results.jsonl").read_text() == '{"id": "a", "params": {}}\n'


def test_an_interrupted_run_is_not_a_result_and_runs_again(tmp_path):
    study = make_study(seeds=1, samples=1)
    all_cases = cases(study)

    def stopped_once(case):
        return {**fake_run(case), "outcome": "interrupted"} if case.id == all_cases[1].id else fake_run(case)

    first = run_sweep(all_cases, Results(tmp_path, columns(study)), workers=1, fn=stopped_once)
    assert len(first.rows) == len(all_cases) - 1
    again = run_sweep(all_cases, Results(tmp_path, columns(study)), workers=1, fn=fake_run)
    assert (again.resumed, again.ran, len(again.rows)) == (len(all_cases) - 1, 1, len(all_cases))
