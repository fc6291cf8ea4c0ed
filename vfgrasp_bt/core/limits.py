"""The recipe's hard limits (`limits:`), enforced below the tree by the guard wrappers whatever a
behaviour asks. Each field declares its default, unit, range and doc once: the recipe loader
validates the section from these declarations (`params_of(Limits)`)."""

from __future__ import annotations

from dataclasses import dataclass

from vfgrasp_bt.core.params import param


@dataclass(frozen=True)
class Limits:
    """Hard per-recipe limits of the hand and the arm."""

    max_closure: float = param(1.0, "1", (0.0, 1.0), "largest finger closure commanded (0 open, 1 closed)")
    min_closure: float = param(0.0, "1", (0.0, 1.0), "smallest finger closure commanded")
    max_current_ma: float = param(1000.0, "mA", (0.0, 5000.0), "largest motor current (grip force)")
    max_grip_force_n: float = param(100.0, "N", (0.05, 1000.0),
                                    "largest grip force per finger the cell's force estimate may read: at it a "
                                    "finger's closure may not increase, above it the finger opens by a step "
                                    "(set it below the product's damage force)")
    max_closure_speed_per_s: float = param(2.0, "1/s", (0.0, 100.0),
                                           "fastest change of closure, in closure per second")
    max_arm_speed_mm_s: float = param(300.0, "mm/s", (0.0, 2000.0), "fastest arm speed")
    max_arm_accel_mm_s2: float = param(5000.0, "mm/s^2", (0.0, 50000.0),
                                       "largest arm acceleration (a move without one uses the arm's default)")
    workspace_min_mm: tuple[float, float, float] = param((-500.0, -500.0, 0.0), "mm", None,
                                                         "lowest x, y, z the arm may be sent to")
    workspace_max_mm: tuple[float, float, float] = param((500.0, 500.0, 400.0), "mm", None,
                                                         "highest x, y, z the arm may be sent to")
