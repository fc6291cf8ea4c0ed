"""Run many independent cases (bench runs, sweep cases) on local worker processes or a Ray cluster.

Every case is a picklable value handed to a module-level function; results come back in case
order whatever the number of workers, so a bench prints the same table with 1 worker or 8.
Workers are spawned (not forked): MuJoCo's rendering context and the py_trees blackboard are per
process, and a spawned worker starts from a clean interpreter. The simulated cell is
deterministic, so a case gives the same result in any worker. A worker whose parent is gone (the
command was killed) ends itself rather than run or wait on.

`on_result(index, result)` is called in the parent as each case finishes (in completion order),
for progress output and for writing results as they come.
"""

from __future__ import annotations

import multiprocessing
import os
import resource
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from typing import Any, TypeVar

C = TypeVar("C")
R = TypeVar("R")


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)

def add_ray_option(p: Any, what: str = "run") -> None:
    """The `--ray ADDRESS` option of the commands that run cases on the executor."""
    p.add_argument("--ray", metavar="ADDRESS",
                   help=f"{what} on a Ray cluster: 'auto' (the one this machine belongs to), 'local' (a new local "
                        "instance with --workers CPUs) or an address (pip install 'vfgrasp-bt[cluster]')")



class ExecutorError(RuntimeError):
    """A case raised in a worker, or the cluster could not be reached."""


@dataclass
class Progress:
    """A one-line progress report with an ETA, on stderr (redrawn in place on a terminal)."""

    total: int
    label: str = "cases"
    stream: Any = field(default_factory=lambda: sys.stderr)
    started: float = field(default_factory=time.perf_counter)
    done: int = 0
    skipped: int = 0

    def line(self, note: str = "") -> str:
        elapsed = time.perf_counter() - self.started
        ran = self.done - self.skipped
        left = self.total - self.done
        eta = f", ETA {_duration(elapsed / ran * left)}" if ran and left else ""
        width = 24
        filled = round(width * self.done / self.total) if self.total else width
        bar = "#" * filled + "." * (width - filled)
        return (f"[{bar}] {self.done}/{self.total} {self.label}, {_duration(elapsed)}{eta}"
                f"{f'  {note}' if note else ''}")

    def step(self, note: str = "", skipped: bool = False) -> None:
        self.done += 1
        self.skipped += skipped
        self.show(note)

    def show(self, note: str = "") -> None:
        try:
            if self.stream.isatty():
                self.stream.write("\r\x1b[2K" + self.line(note) + ("\n" if self.done >= self.total else ""))
            else:
                self.stream.write(self.line(note) + "\n")
            self.stream.flush()
        except (OSError, ValueError):  # a closed stream must not stop the work
            pass


def _duration(s: float) -> str:
    s = max(0.0, s)
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


def run_cases(fn: Callable[[C], R], cases: Sequence[C], *, workers: int = 1, ray: str | None = None,
              on_result: Callable[[int, R], None] | None = None, ray_num_cpus: int | None = None) -> list[R]:
    """`[fn(c) for c in cases]`, on `workers` local processes (1: in this process) or on the Ray
    cluster at `ray` ('auto', 'local' for a new local instance, or an address)."""
    if not cases:
        return []
    if ray is not None:
        return _run_ray(fn, cases, ray, on_result, ray_num_cpus)
    if workers <= 1 or len(cases) == 1:
        out = []
        for i, c in enumerate(cases):
            r = fn(c)
            out.append(r)
            if on_result is not None:
                on_result(i, r)
        return out
    return _run_local(fn, cases, min(workers, len(cases)), on_result)


def cpu_seconds() -> float:
    """CPU time used by this process and by its ended child processes (e.g. a closed pool's workers)."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


def _watch_parent(parent: int) -> None:
    """A worker's first job: a thread that ends the worker once `parent` is no longer its parent."""
    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _run_local(fn: Callable[[C], R], cases: Sequence[C], workers: int,
               on_result: Callable[[int, R], None] | None) -> list[R]:
    results: list[Any] = [None] * len(cases)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_watch_parent,
                             initargs=(os.getpid(),)) as pool:
        pending: dict[Future[R], int] = {pool.submit(fn, c): i for i, c in enumerate(cases)}
        try:
            while pending:
                finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in finished:
                    i = pending.pop(fut)
                    try:
                        results[i] = fut.result()
                    except Exception as e:  # name the case, keep the worker's message
                        raise ExecutorError(f"case {i + 1} of {len(cases)} failed in a worker: "
                                            f"{type(e).__name__}: {e}") from e
                    if on_result is not None:
                        on_result(i, results[i])
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise
    return results


def _run_ray(fn: Callable[[C], R], cases: Sequence[C], address: str,
             on_result: Callable[[int, R], None] | None, num_cpus: int | None) -> list[R]:
    try:
        import ray as ray_module
    except ImportError:
        raise ExecutorError("--ray needs Ray: pip install 'vfgrasp-bt[cluster]'") from None
    started_here = not ray_module.is_initialized()
    # ray.init installs its own SIGINT / SIGTERM handlers and shutdown does not put ours back
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    if started_here:
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                                  "configure_logging": False}
        if address == "local":
            kwargs["num_cpus"] = num_cpus or default_workers()
        else:
            kwargs["address"] = address
        try:
            ray_module.init(**kwargs)
        except Exception as e:  # noqa: BLE001 - Ray raises many kinds; say where it failed
            raise ExecutorError(f"cannot start or reach the Ray cluster at {address!r}: {e}") from None
    try:
        remote = ray_module.remote(num_cpus=1)(fn)
        refs = {remote.remote(c): i for i, c in enumerate(cases)}
        results: list[Any] = [None] * len(cases)
        while refs:
            ready, _ = ray_module.wait(list(refs), num_returns=1)
            for ref in ready:
                i = refs.pop(ref)
                try:
                    results[i] = ray_module.get(ref)
                except Exception as e:  # a task error: name the case
                    raise ExecutorError(f"case {i + 1} of {len(cases)} failed on the cluster: {e}") from e
                if on_result is not None:
                    on_result(i, results[i])
        return results
    finally:
        if started_here:
            ray_module.shutdown()
            if threading.current_thread() is threading.main_thread():
                for s, h in handlers.items():
                    if h is not None:
                        signal.signal(s, h)
