"""What `run_recipe` takes and returns: `RunOptions`, `RunResult`, and the exception a stop signal raises."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class RunOptions:
    """How a run is run and recorded: its cell-time limit, its folder (`run_dir`, or a new one under
    `runs_root`), how often a camera frame is kept and in which format, whether SIGINT/SIGTERM stop it,
    progress and interim-summary periods, and the live view (`live_port`, `tree_view`)."""

    timeout_s: float = 120.0
    run_dir: Path | None = None
    runs_root: Path = Path("runs")
    frames_every: int = 1
    image_format: str = "png"
    handle_signals: bool = True
    quiet: bool = False
    progress_period_s: float = 1.0
    summary_period_s: float = 1.0
    """Wall time between interim summary.json updates while nothing happens (events update it too)."""
    live_port: int | None = None
    tree_view: bool = False


@dataclass
class RunResult:
    """How a run ended (`outcome`: success, failure, error, interrupted, timeout), why, where it was
    recorded, and its summary."""

    outcome: str
    reason: str
    run_dir: Path
    summary: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.outcome == "success"


class StopRequested(Exception):
    """A signal asked the run to stop."""
