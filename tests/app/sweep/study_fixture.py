"""A study built directly (no recipe is loaded), and a cheap stand-in for a case's run, for the tests of
cases, results and summary."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vfgrasp_bt.app.sweep.cases import SweepCase
from vfgrasp_bt.app.sweep.spec import Item, Parameter, Study
from vfgrasp_bt.core.params import Param


def make_study(seeds: int = 2, samples: int = 3, items: tuple[str, ...] = ("cream_puff", "tofu")) -> Study:
    speed = Parameter("squeeze_speed", "random", low=0.02, high=0.06, declaration=Param("speed", float, 0.04, "1/s"))
    ifg3 = Parameter("squeeze_thresholds.ifg3", "grid", (0.3, 0.6), declaration=Param("ifg3", float, unit="mm"))
    stall = Parameter("contact_stall_frames", "random", low=0, high=5, declaration=Param("stall_frames", int, 3))
    return Study("test", Path("study.yaml"), Path("trees/cream_puff.yaml"), "f" * 64, (ifg3, speed, stall),
                 tuple(Item(i, i, f"{i}:0123") for i in items), (("sim", "abc"),), tuple(range(seeds)), samples)


def fake_run(case: SweepCase) -> dict[str, Any]:
    """A row that follows from the case: success below a squeeze speed, damage at the low IfG3 threshold."""
    p = dict(case.params)
    return {"id": case.id, "params": p, "item": case.item_label, "seed": case.seed, "cell": case.cell,
            "success": p["squeeze_speed"] < 0.04, "outcome": "success", "reason": "",
            "lifted": True, "placed": True, "dropped": False, "damaged": p["squeeze_thresholds.ifg3"] < 0.5,
            "peak_pad_force_n": 1.5, "index": "ifg3", "index_value": 0.7, "threshold": 0.6, "wall_s": 0.01}
