"""The region-of-interest pipeline equals the naive full-frame reference on a squeeze.

Stated tolerances: hand and object masks, areas, centroids, contact overlaps and IfG1, IfG2,
IfG4 are identical (1e-9); tracked points and IfG3 differ only where the flow's pyramid is
built on a crop instead of the whole frame: IfG3 within 0.05 mm, the same points tracked.
"""

from __future__ import annotations

import pytest

from tests.core.perception.conftest import TWO_COLOURS, learn_model
from vfgrasp_bt.core.perception.ifg import GraspIndexMonitor, IfGThresholds
from vfgrasp_bt.core.perception.naive import NaiveGraspIndexMonitor, NaivePerceiver
from vfgrasp_bt.core.perception.pipeline import Perceiver
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.perception.synthetic import ObjectSpec, ObjectState, SyntheticScene, squeeze_script


@pytest.mark.parametrize("size", [(424, 240), (640, 480)])
def test_roi_pipeline_equals_the_naive_reference(size):
    scene = SyntheticScene(*size, seed=11, depth_hole_share=0.02,
                           obj=ObjectSpec(colors_bgr=TWO_COLOURS, dome_m=0.004))
    settings = PerceptionSettings(track_points=150)
    start = ObjectState(angle_deg=15.0)
    model = learn_model(scene, start, closure=0.4, settings=settings)
    steps = squeeze_script(scene, 45, start, start_closure=0.5, speed_per_frame=0.006, press_closure=0.03,
                           drift_px_per_frame=0.4, turn_deg_per_frame=0.3)
    roi, naive = Perceiver(settings), NaivePerceiver(settings)
    thresholds = IfGThresholds(ifg1=2.0, ifg2=6.0, ifg3=0.8, ifg4=0.15)  # both monitors alike: any values do
    m_roi = GraspIndexMonitor(thresholds, settings)
    m_naive = NaiveGraspIndexMonitor(thresholds, settings)
    contact_seen = False
    for i, s in enumerate(steps):
        frame = scene.render(s.closure, s.object_state, index=i)
        a, b = roi.observe(frame, model), naive.observe(frame, model)
        for n in ("left", "right"):
            assert a.hand[n].area_px == b.hand[n].area_px
            assert a.hand[n].centroid_px == pytest.approx(b.hand[n].centroid_px, abs=1e-9)
            assert a.contact.overlap_px(n) == b.contact.overlap_px(n)
        contact_seen |= a.contact.all
        assert a.obj.area_px == b.obj.area_px
        assert a.obj.centroid_px == pytest.approx(b.obj.centroid_px, abs=1e-9)
        assert a.obj.orientation_deg == pytest.approx(b.obj.orientation_deg, abs=1e-9)
        if i == 0:
            m_roi.start(frame, a)
            m_naive.start(frame, b)
            continue
        va, vb = m_roi.update(frame, a), m_naive.update(frame, b)
        assert (va.ifg1, va.ifg2, va.ifg4) == pytest.approx((vb.ifg1, vb.ifg2, vb.ifg4), abs=1e-9)
        assert va.ifg3 == pytest.approx(vb.ifg3, abs=0.05)
        assert va.tracked_points == vb.tracked_points
        assert va.satisfied[:2] == vb.satisfied[:2] and va.satisfied[3] == vb.satisfied[3]
    assert contact_seen
