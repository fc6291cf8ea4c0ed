"""Stereo-like depth noise: off by default, z^2 growth, holes, deterministic per seed and frame."""

from __future__ import annotations

import numpy as np
import pytest

from drivers.sim.noise import DepthNoise


def plane(z_m: float = 0.2, shape=(60, 80)) -> np.ndarray:
    return np.full(shape, z_m, np.float32)


def test_inactive_noise_returns_the_input_untouched():
    d = plane()
    assert DepthNoise().apply(d, 0, 0) is d
    assert not DepthNoise().active


def test_sigma_grows_with_the_square_of_the_distance():
    n = DepthNoise(sigma_mm_at_1m=5.0)
    near, far = n.apply(plane(0.2, (200, 200)), 1, 3), n.apply(plane(0.4, (200, 200)), 1, 3)
    s_near, s_far = float(np.std(near - 0.2)), float(np.std(far - 0.4))
    assert s_near == pytest.approx(5e-3 * 0.04, rel=0.05)
    assert s_far / s_near == pytest.approx(4.0, rel=0.1)


def test_holes_and_edges_and_invalid_pixels_stay_zero():
    d = plane()
    d[:, 40:] = 0.3  # a 100 mm step: an occlusion edge
    d[0, 0] = 0.0  # no data stays no data
    out = DepthNoise(hole_fraction=0.1, edge_holes=True).apply(d, 2, 5)
    assert out[0, 0] == 0.0
    assert np.all(out[:, 40] == 0.0), "the depth edge becomes a hole"
    share = float(np.mean(out[:, :39] == 0.0))
    assert 0.05 < share < 0.15
    assert np.all(out >= 0.0)


def test_deterministic_per_seed_and_frame():
    n = DepthNoise(sigma_mm_at_1m=3.0, hole_fraction=0.05)
    a, b = n.apply(plane(), 7, 11), n.apply(plane(), 7, 11)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, n.apply(plane(), 7, 12))
    assert not np.array_equal(a, n.apply(plane(), 8, 11))
