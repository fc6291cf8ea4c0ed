"""Trapezoidal straight-line segments and braking for the simulated four-axis arm."""

from __future__ import annotations

import numpy as np
import pytest

from drivers.sim.motion import ArmLimits, Brake, Segment


def test_a_long_move_accelerates_cruises_and_decelerates():
    start, goal = np.zeros(4), np.array([300.0, 0.0, 0.0, 0.0])
    seg = Segment.plan(start, goal, speed_mm_s=100.0, accel_mm_s2=1000.0, limits=ArmLimits())
    assert seg.t_acc_s == pytest.approx(0.1)
    assert seg.duration_s == pytest.approx(0.2 + (300.0 - 10.0) / 100.0)
    pose, vel = seg.at(seg.t_acc_s)
    assert pose[0] == pytest.approx(5.0) and vel[0] == pytest.approx(100.0)
    pose, vel = seg.at(seg.duration_s)
    assert np.allclose(pose, goal) and np.allclose(vel, 0.0)
    pose, _ = seg.at(seg.duration_s / 2)
    assert pose[0] == pytest.approx(150.0)


def test_a_short_move_is_a_triangle_below_the_speed():
    seg = Segment.plan(np.zeros(4), np.array([0.0, 0.0, 4.0, 0.0]), 500.0, 1000.0, ArmLimits())
    assert seg.t_cruise_s == 0.0 and seg.t_acc_s == pytest.approx(np.sqrt(4.0 / 1000.0))
    peak = max(float(np.linalg.norm(seg.at(t)[1][:3])) for t in np.linspace(0, seg.duration_s, 101))
    assert peak < 500.0


def test_rotation_can_dominate_the_duration():
    lim = ArmLimits()
    seg = Segment.plan(np.zeros(4), np.array([1.0, 0.0, 0.0, 180.0]), 500.0, 20000.0, lim)
    assert seg.duration_s >= 180.0 / lim.max_r_speed_deg_s
    assert np.allclose(seg.at(seg.duration_s)[0], [1.0, 0.0, 0.0, 180.0])


def test_brake_stops_at_constant_deceleration():
    b = Brake(np.zeros(4), np.array([200.0, 0.0, 0.0, 0.0]), accel_mm_s2=2000.0, r_accel_deg_s2=3000.0)
    assert b.duration_s == pytest.approx(0.1)
    pose, vel = b.at(1.0)
    assert pose[0] == pytest.approx(10.0) and np.allclose(vel, 0.0), "v^2 / 2a = 10 mm"
    assert Brake(np.ones(4), np.zeros(4), 2000.0, 3000.0).at(0.5)[0].tolist() == [1.0] * 4
