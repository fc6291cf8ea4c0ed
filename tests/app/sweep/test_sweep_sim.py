"""A sweep on the simulated cell: two local workers and a local Ray instance with 2 CPUs give the same
rows, and a case whose override equals the recipe's own value gives the bench's row for that run."""

from __future__ import annotations

import json

import pytest

from vfgrasp_bt.app.bench import recipes
from vfgrasp_bt.app.cli import main

SPEC = """\
sweep: puff-ifg3
recipe: cream_puff
params:
  squeeze_thresholds.ifg3: {grid: [0.45 mm, 0.6 mm]}
items: [cream_puff]
seeds: 1
"""
WALL = ("wall_s",)


def rows(out: str) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in WALL} for r in json.loads(out)["rows"]]


@pytest.mark.sim
@pytest.mark.slow
def test_local_workers_and_ray_give_the_same_rows_and_the_benchs(tmp_path, capsys):
    pytest.importorskip("ray")
    spec = tmp_path / "study.yaml"
    spec.write_text(SPEC)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "local"), "--workers", "2", "--json"]) == 0
    local = rows(capsys.readouterr().out)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "ray"), "--ray", "local", "--workers", "2",
                 "--json"]) == 0
    on_ray = rows(capsys.readouterr().out)
    assert on_ray == local and len(local) == 2
    assert [r["params"]["squeeze_thresholds.ifg3"] for r in local] == pytest.approx([0.45, 0.6])

    assert recipes.main(["--recipes", "cream_puff", "--seeds", "1", "--json", "--workers", "1"]) in (0, 2)
    bench = json.loads(capsys.readouterr().out)["runs"][0]
    same = local[0]  # 0.45 mm is the cream puff recipe's own threshold
    for key in ("success", "outcome", "reason", "peak_pad_force_n", "index", "index_value", "threshold"):
        assert same[key] == bench[key], key
