"""What a run reports about itself: a record per stage (how often it ran, when, how it ended), the
closing text of a run, the ground-truth check of a simulated run, and node paths for people."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from py_trees.common import Status


@dataclass
class StageRecord:
    """One stage of the tree as the runner saw it at the end of each tick."""

    path: str
    tag: str
    first_running_s: float | None = None
    ended_s: float | None = None
    status: str = "not run"
    runs: int = 0
    message: str = ""

    def observe(self, status: Status, now_s: float, message: str) -> None:
        """Follow the node's status after a tick: a run begins when it turns running, or when it
        finishes without having been seen running (it started and ended within one tick)."""
        if status == Status.RUNNING and self.status != "running":
            self.runs += 1
            if self.first_running_s is None:
                self.first_running_s = now_s
            self.status = "running"
        elif status in (Status.SUCCESS, Status.FAILURE) and self.status in ("running", "not run"):
            if self.status == "not run":
                self.runs += 1
                self.first_running_s = self.first_running_s if self.first_running_s is not None else now_s
            self.status = status.value.lower()
            self.ended_s = now_s
            self.message = message


def summary_text(s: dict[str, Any], run_dir: Path) -> str:
    """The lines printed when a run ends: outcome, times, every stage that ran, ground truth."""
    why = f" ({s['failure_reason']})" if s["failure_reason"] else ""
    lines = [f"== {s.get('recipe', '?')} on {s['cell']}: {s['outcome'].upper()}{why}",
             f"   cell time {s['cell_time_s']:.2f} s, wall {s['wall_time_s']:.2f} s, {s['ticks']} ticks"]
    for st in s["stages"]:
        if st["status"] == "not run":
            continue
        dur = (st["ended_s"] or 0) - (st["first_running_s"] or 0) if st["ended_s"] else None
        took = f"  {dur:.2f} s" if dur is not None else ""
        runs = f"  x{st['runs']}" if st["runs"] > 1 else ""
        lines.append(f"   {st['status']:>8}  {readable_name(st['path'])}{took}{runs}")
    truth = s.get("ground_truth")
    if truth:
        keys = [k for k in ("lifted", "dropped", "placed", "damaged", "peak_pad_force_n") if k in truth]
        if keys:
            lines.append("   ground truth: " + ", ".join(f"{k}={fmt(truth[k])}" for k in keys))
    safe = s.get("safe_state") or {}
    if safe.get("problems"):
        lines.append("   SAFE STATE FAILED: " + "; ".join(safe["problems"]))
    if s.get("ground_truth_disagrees"):
        lines.append("   WARNING: the tree succeeded but ground truth says "
                     + " and ".join(s["ground_truth_disagrees"]) + " (the behaviours cannot see ground truth)")
    lines.append(f"   run folder: {run_dir}")
    return "\n".join(lines)


def truth_disagrees(outcome: str, truth: dict[str, Any] | None, placed: bool = False) -> list[str]:
    """What a simulated cell's ground truth says against a successful run: the item dropped or
    damaged, or not placed when the tree says it placed it (a probe that never lifts or places is
    not judged on lifted / placed)."""
    if outcome != "success" or not isinstance(truth, dict):
        return []
    out = [what for what in ("dropped", "damaged") if truth.get(what)]
    if placed and truth.get("placed") is False:
        out.append("not placed")
    return out


_ANONYMOUS = re.compile(r"^(sequence|selector|parallel)(\[\d+\])?$")
_INDEX = re.compile(r"\[\d+\]$")


def readable_name(node_path: str) -> str:
    """A node path for people: anonymous composites and list indices dropped.
    'sequence[1]/retry/sequence[0]/grasp/sequence[1]/close_until_contact' -> 'retry/grasp/close_until_contact'."""
    segs = node_path.split("/")
    keep = [_INDEX.sub("", s) for s in segs[:-1] if not _ANONYMOUS.match(s)]
    return "/".join([*keep, _INDEX.sub("", segs[-1])])


def short_name(node_path: str) -> str:
    """The last segment of a node path without its index: 'a/sequence[1]/squeeze' -> 'squeeze'."""
    return node_path.rsplit("/", 1)[-1].split("[", 1)[0]


def is_short(v: Any) -> bool:
    """Whether an event value fits on a progress line (a scalar of under 40 characters)."""
    return isinstance(v, (int, float, str, bool)) and len(str(v)) < 40


def fmt(v: Any) -> str:
    """A value for a progress line: floats to 3 significant digits, mappings inline."""
    if isinstance(v, float):
        return f"{v:.3g}"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {fmt(x)}" for k, x in v.items()) + "}"
    return str(v)
