"""The benches on the executor: the same rows, in the same order, with one worker, two, or Ray."""

from __future__ import annotations

import argparse
import json

import pytest

from vfgrasp_bt.app.bench import _runs as R
from vfgrasp_bt.app.bench import recipes


def test_worker_counts_parse_and_refuse():
    p = argparse.ArgumentParser()
    R.add_executor_options(p)
    assert p.parse_args(["--workers", "1,2"]).workers == (1, 2)
    assert p.parse_args([]).workers is None
    for bad in ("0", "two", "1,,2"):
        with pytest.raises(SystemExit):
            p.parse_args(["--workers", bad])


def test_timing_text_names_the_ratio_and_the_verdict():
    t = R.BenchTiming([1, 2], [100.0, 55.0], True)
    assert t.text() == "wall time 1 worker: 100.0 s; 2 workers: 55.0 s (0.55 of 1); per-run results (wall times " \
                       "aside) identical"
    assert "DIFFERENT" in R.BenchTiming([1, 2], [1.0, 1.0], False).text()


@pytest.mark.sim
@pytest.mark.slow
def test_one_and_two_workers_and_ray_give_the_same_rows(capsys):
    pytest.importorskip("ray")
    base = ["--recipes", "toy_cake", "--seeds", "2", "--no-randomise", "--json"]
    assert recipes.main([*base, "--workers", "1,2"]) == 0
    local = json.loads(capsys.readouterr().out)
    assert local["executor"]["workers"] == [1, 2] and local["executor"]["identical"] is True
    assert [(r["recipe"], r["seed"], r["success"]) for r in local["runs"]] == [("toy_cake", 0, True),
                                                                              ("toy_cake", 1, True)]
    assert recipes.main([*base, "--ray", "local", "--workers", "2"]) == 0
    on_ray = json.loads(capsys.readouterr().out)
    assert [R.strip_wall(r) for r in on_ray["runs"]] == [R.strip_wall(r) for r in local["runs"]]
