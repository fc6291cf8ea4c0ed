"""executor: results in case order whatever the workers, errors name the case, progress lines."""

from __future__ import annotations

import io

import pytest

from vfgrasp_bt.app import executor as E


def square_after(case: tuple[int, int]) -> tuple[int, int]:
    """A case whose work takes longer for earlier cases, so completion order differs from case order."""
    i, n = case
    total = 0
    for k in range(200_000 * (n - i)):
        total += k % 7
    return i, i * i


def boom(case: int) -> int:
    if case == 2:
        raise ValueError("no third case")
    return case


def test_in_process_and_workers_give_the_same_results_in_case_order():
    cases = [(i, 4) for i in range(4)]
    seen: list[int] = []
    one = E.run_cases(square_after, cases, workers=1)
    two = E.run_cases(square_after, cases, workers=2, on_result=lambda i, _r: seen.append(i))
    assert one == two == [(i, i * i) for i in range(4)]
    assert sorted(seen) == [0, 1, 2, 3]


def test_a_failing_case_is_named():
    with pytest.raises(E.ExecutorError, match=r"case 3 of 4 failed in a worker: ValueError: no third case"):
        E.run_cases(boom, [0, 1, 2, 3], workers=2)
    with pytest.raises(ValueError, match="no third case"):
        E.run_cases(boom, [0, 1, 2, 3], workers=1)


def test_no_cases():
    assert E.run_cases(boom, [], workers=4) == []


def test_progress_line_counts_and_estimates():
    out = io.StringIO()
    p = E.Progress(total=4, label="runs", stream=out, started=0.0)
    p.started = __import__("time").perf_counter() - 10.0
    p.step("sausage seed 0 ok")
    line = out.getvalue().strip()
    assert line.startswith("[######..................] 1/4 runs, 10 s, ETA 30 s")
    assert line.endswith("sausage seed 0 ok")
    p.step(skipped=True)
    assert "2/4 runs" in out.getvalue().splitlines()[-1]


def test_default_workers_is_positive():
    assert E.default_workers() >= 1


def test_ray_gives_the_same_results_as_local_workers():
    pytest.importorskip("ray")
    import signal

    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    cases = [(i, 3) for i in range(3)]
    seen: list[int] = []
    on_ray = E.run_cases(square_after, cases, ray="local", ray_num_cpus=2, on_result=lambda i, _r: seen.append(i))
    assert on_ray == E.run_cases(square_after, cases, workers=2) == [(i, i * i) for i in range(3)]
    assert sorted(seen) == [0, 1, 2]
    assert {s: signal.getsignal(s) for s in before} == before, "Ray's signal handlers must not outlive it"


def test_a_worker_ends_itself_when_its_parent_is_gone():
    import subprocess
    import sys

    # the watch is told a parent this process does not have, as a worker sees it once its parent was killed
    script = ("import threading; from vfgrasp_bt.app import executor as E; E._watch_parent(-1); "
              "threading.Event().wait()")
    done = subprocess.run([sys.executable, "-c", script], timeout=60)
    assert done.returncode == 1
