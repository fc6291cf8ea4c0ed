"""SimWorld: lockstep time, substeps, placement within the catalogue's ranges, removal."""

from __future__ import annotations

import math

import pytest

from drivers.sim.catalogue import load_object
from drivers.sim.world import SimWorld


@pytest.fixture(scope="module")
def world():
    w = SimWorld(load_object("toy_cake"), 424, 240, fps=30.0, seed=3)
    yield w
    w.close()


def test_one_frame_advances_exactly_one_frame_period(world):
    t0 = world.time_s
    world.advance_frame()
    assert world.time_s - t0 == pytest.approx(1 / 30)
    assert world.substeps * world.timestep_s == pytest.approx(1 / 30)


def test_placement_is_within_the_ranges_and_below_the_hand(world):
    p = world.spec.placement
    got = world.place_object()
    assert world.object_present
    assert p.x_mm[0] <= got["dx_mm"] <= p.x_mm[1] and p.y_mm[0] <= got["dy_mm"] <= p.y_mm[1]
    x, y, _, _r = world.arm.pose
    assert math.hypot(got["x_mm"] - x, got["y_mm"] - y) == pytest.approx(math.hypot(got["dx_mm"], got["dy_mm"]))
    second = world.place_object()
    assert second != got or p.x_mm[0] == p.x_mm[1], "each feed draws a new offset"
    world.remove_object()
    assert not world.object_present


def test_a_world_without_an_object_cannot_feed():
    w = SimWorld(None, 424, 240)
    try:
        with pytest.raises(RuntimeError, match="no object"):
            w.place_object()
    finally:
        w.close()
