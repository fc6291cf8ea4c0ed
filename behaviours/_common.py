"""Small helpers the grasp stages share: perception settings from the blackboard, finger
closures, and reading the latest observation."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from behaviours.base import VfBehaviour
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.lift_paths import Waypoint
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.preshape import Preshape
from vfgrasp_bt.core.types import HandState

if TYPE_CHECKING:
    from drivers.protocols import Motion

DEFAULT_SETTINGS = PerceptionSettings()


def as_settings(value: Any) -> PerceptionSettings:
    """PerceptionSettings from None (defaults), an instance, or a mapping of field values."""
    if value is None:
        return DEFAULT_SETTINGS
    if isinstance(value, PerceptionSettings):
        return value
    if isinstance(value, Mapping):
        names = {f.name for f in dataclasses.fields(PerceptionSettings)}
        return PerceptionSettings(**{k: v for k, v in value.items() if k in names})
    raise TypeError(f"perception settings must be a mapping or PerceptionSettings, got {type(value).__name__}")


def settings_of(b: VfBehaviour) -> PerceptionSettings:
    """The run's perception settings (written by `perceive`), or the defaults."""
    return as_settings(b.read(K.PERCEPTION_SETTINGS))


def closures(state: HandState | None, fingers: tuple[str, ...]) -> dict[str, float]:
    if state is None:
        return dict.fromkeys(fingers, 0.0)
    return {f: float(state.closure(f)) for f in fingers}


def preshape_closure(choice: Preshape | None) -> float:
    """The closure an approach's choice (`/grasp/preshape`, see `approach`) asks the hand to open no
    further than: a hand pre-shaped for a low item skims the table, opening wider would push the
    fingertips into it (0: no such choice)."""
    return choice.closure if choice is not None else 0.0


def fmt_closures(values: Mapping[str, float]) -> str:
    return ", ".join(f"{f} {v:.3f}" for f, v in values.items())


def start_leg(b: VfBehaviour, legs: Sequence[Waypoint], leg: int) -> Motion | None:
    """Send the arm of stage `b` along leg `leg` of `legs` (an acceleration of 0: the arm's own);
    None past the last leg."""
    if leg >= len(legs):
        return None
    w = legs[leg]
    return b.require_cell().arm.move_to(w.pose, w.speed_mm_s, w.accel_mm_s2 or None)
