"""A one-dimensional squeeze world for force behaviours on the mock hand: a free elastic object
between two pads. Pad positions follow the fingers' closures; both pads feel k times the
compression; the object centres itself between the pads while held (no friction with the table).
Also the stiffness estimates force stages read, accepted and refused."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from drivers.mock import MockRig, cell_from_rig, make_rig
from vfgrasp_bt.core.stiffness_probe import StiffnessEstimate


@dataclass
class SqueezeWorld:
    rig: MockRig
    width_mm: float = 50.0
    k_n_per_mm: float = 0.5
    travel_mm_per_closure: float = 60.0
    gap_mm: float = 110.0
    noise_n: float = 0.0
    law: Callable[[float], float] | None = None  # force (N) of compression (mm); None: Hooke
    seed: int = 0
    present: bool = True
    centre_mm: float = 0.0
    _rng: np.random.Generator = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        for f in self.rig.hand.fingers:
            self.rig.hand.block_at[f] = None

    def pads_mm(self) -> tuple[float, float]:
        c = self.rig.hand.closure
        return (-self.gap_mm / 2 + c["left"] * self.travel_mm_per_closure,
                self.gap_mm / 2 - c["right"] * self.travel_mm_per_closure)

    def compression_mm(self) -> float:
        left, right = self.pads_mm()
        return max(0.0, self.width_mm - (right - left)) if self.present else 0.0

    def contact_closure(self) -> float:
        """Closure per finger at which a centred object is first touched."""
        return (self.gap_mm - self.width_mm) / 2 / self.travel_mm_per_closure

    def read(self) -> dict[str, float]:
        delta = self.compression_mm()
        if delta > 0:
            left, right = self.pads_mm()
            self.centre_mm = (left + right) / 2
        force = self.k_n_per_mm * delta if self.law is None else (self.law(delta) if delta > 0 else 0.0)
        out = {}
        for f in self.rig.hand.fingers:
            noise = self._rng.normal(0.0, self.noise_n) if self.noise_n else 0.0
            out[f] = max(0.0, force + noise)
        return out


def squeeze_cell(**world):
    """A mock cell whose force source is a SqueezeWorld; returns (cell, rig, world)."""
    rig = make_rig()
    w = SqueezeWorld(rig, **world)
    rig.force = w  # type: ignore[assignment]
    return cell_from_rig(rig), rig, w


def accepted_estimate(k: float, width_mm: float = 50.0, mass_g: float = 20.0, **fields) -> StiffnessEstimate:
    """An accepted stiffness estimate as `estimate_stiffness` writes it (50 x 50 x 40 mm, soft)."""
    return StiffnessEstimate(width_mm=width_mm, depth_mm=50.0, height_mm=40.0, mass_g=mass_g,
                             **{"stiffness_n_per_mm": k, "klass": "soft", **fields})


def refused_estimate(reason: str, mass_g: float = 20.0, **fields) -> StiffnessEstimate:
    """A refused stiffness probe's record (50 x 50 x 40 mm)."""
    return StiffnessEstimate(width_mm=50.0, depth_mm=50.0, height_mm=40.0, mass_g=mass_g, refused=reason, **fields)
