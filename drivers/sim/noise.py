"""Optional stereo-like depth noise and holes for the simulated D405.

Active stereo depth error grows with the square of the distance (sigma_z = sigma_at_1m * z^2);
holes appear at depth edges (occlusion shadows where the two imagers disagree) and as random
dropouts. Deterministic: the noise of frame n depends only on the seed and n.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DepthNoise:
    sigma_mm_at_1m: float = 0.0
    hole_fraction: float = 0.0
    edge_holes: bool = False
    edge_jump_mm: float = 8.0

    @property
    def active(self) -> bool:
        return self.sigma_mm_at_1m > 0 or self.hole_fraction > 0 or self.edge_holes

    def apply(self, depth_m: np.ndarray, seed: int, frame_index: int) -> np.ndarray:
        if not self.active:
            return depth_m
        rng = np.random.default_rng([seed, frame_index, 0x5EED])
        out = depth_m.astype(np.float32, copy=True)
        valid = out > 0
        if self.sigma_mm_at_1m > 0:
            sigma_m = self.sigma_mm_at_1m / 1000.0 * out * out
            out = out + rng.standard_normal(out.shape).astype(np.float32) * sigma_m
        holes = np.zeros(out.shape, dtype=bool)
        if self.hole_fraction > 0:
            holes |= rng.random(out.shape) < self.hole_fraction
        if self.edge_holes:
            jump = self.edge_jump_mm / 1000.0
            dx = np.abs(np.diff(depth_m, axis=1, prepend=depth_m[:, :1])) > jump
            dy = np.abs(np.diff(depth_m, axis=0, prepend=depth_m[:1, :])) > jump
            holes |= dx | dy
        out[holes | ~valid] = 0.0
        return np.maximum(out, 0.0)
