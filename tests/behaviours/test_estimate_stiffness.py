"""estimate_stiffness on the mock hand with a 1-D elastic object of known stiffness."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from behaviours.estimate_stiffness import EstimateStiffness
from drivers.mock import cell_from_rig, make_rig
from tests.behaviours.force_world import squeeze_cell
from tests.behaviours.rooted import behind_sense
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.probe_geometry import PadGapGauge


def run_probe(cell, rig, start_closure, max_ticks=300, **params):
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = start_closure
    probe = EstimateStiffness(name="probe", **params)
    root = behind_sense(cell, probe)
    py_trees.blackboard.Blackboard.set(K.CONTACT_CLOSURE, dict.fromkeys(rig.hand.fingers, start_closure))
    for _ in range(max_ticks):
        root.tick_once()
        cell.act()
        if probe.status != Status.RUNNING:
            break
    return probe, py_trees.blackboard.Blackboard.get(K.STIFFNESS)


@pytest.mark.parametrize(("k", "klass"), [(0.5, "soft"), (5.0, "medium")])
def test_fits_the_known_stiffness_and_classifies(k, klass):
    cell, rig, world = squeeze_cell(k_n_per_mm=k)
    probe, result = run_probe(cell, rig, world.contact_closure())
    assert probe.status == Status.SUCCESS, probe.feedback_message
    assert result.stiffness_n_per_mm == pytest.approx(k, rel=0.03)
    assert result.bound is False and result.r2 > 0.99 and result.refused == ""
    # nominal geometry 50 x 50 x 40 mm, pad 20 x 40 mm: E = k L / A
    assert result.modulus_pa == pytest.approx(k * 50 / (20 * 40) * 1e6, rel=0.03)
    assert result.klass == klass and result.geometry == "nominal"
    assert result.peak_force_n <= 1.5 + k * 2 * 0.006 * 60, "the probe stops near its force limit"
    # both pads press the 1-D item alike: the largest single-pad reading is the mean's peak
    assert result.peak_pad_n == pytest.approx(result.peak_force_n, rel=0.02)
    (event,) = [e for e in probe.events if e.kind == "stiffness"]
    assert event.values["klass"] == klass


def test_stops_at_the_deformation_limit_on_a_very_soft_object():
    cell, rig, world = squeeze_cell(k_n_per_mm=0.05)
    probe, result = run_probe(cell, rig, world.contact_closure())
    assert probe.status == Status.SUCCESS
    assert result.stop.startswith("probe deformation")
    assert result.deformation_mm <= 4.0 + 2 * 0.006 * 60
    assert result.stiffness_n_per_mm == pytest.approx(0.05, rel=0.05)


def test_rigid_object_is_hard_with_a_lower_bound():
    cell, rig, world = squeeze_cell(k_n_per_mm=100.0)
    probe, result = run_probe(cell, rig, world.contact_closure())
    assert probe.status == Status.SUCCESS, probe.feedback_message
    assert result.klass == "hard" and result.bound is True
    assert 10.0 < result.stiffness_n_per_mm <= 100.0, "a lower bound"
    # smaller steps once the force rises steeply: the overshoot is one smallest step (3.6 N here)
    assert result.peak_force_n < 1.5 + 100.0 * 2 * 0.0003 * 60


def test_poor_fit_is_refused_and_says_why():
    # stick-slip: the force jumps once instead of following the deformation
    cell, rig, world = squeeze_cell(law=lambda d: 0.6 if d < 1.0 else 1.0)
    probe, result = run_probe(cell, rig, world.contact_closure(), probe_force_n=10.0)
    assert probe.status == Status.FAILURE
    assert probe.feedback_message.startswith("stiffness not classified: poor Hooke's-law fit: R^2 ")
    assert result.klass is None and result.refused.startswith("poor Hooke's-law fit")


def test_no_force_source_fails_clearly():
    rig = make_rig()
    rig.force = None  # type: ignore[assignment]
    cell = cell_from_rig(rig)
    probe = EstimateStiffness(name="probe")
    probe.setup(cell=cell)
    rig.camera.start()
    probe.tick_once()
    assert probe.status == Status.FAILURE
    assert probe.feedback_message == "this cell has no force source (force: in the cell config)"


def test_width_deformation_needs_depth():
    cell, rig, world = squeeze_cell(k_n_per_mm=0.5)
    probe, _result = run_probe(cell, rig, world.contact_closure(), deformation="width")
    assert probe.status == Status.FAILURE
    assert probe.feedback_message == ("stiffness not classified: the object's width from depth is not "
                                      "available for every loaded sample")


def image_squeeze_cell(k_n_per_mm: float):
    """A SqueezeWorld whose camera renders the synthetic hand at the mock hand's closures: each
    finger of the synthetic scene moves 50 mm per unit closure in its plane (0.05 m half gap)."""
    from drivers.mock import make_rig
    from tests.behaviours.force_world import SqueezeWorld
    from vfgrasp_bt.core.perception.synthetic import SyntheticScene

    scene = SyntheticScene(width=848, height=480, seed=7)
    holder = {}

    def render(index, t_s):
        return scene.render(dict(holder["rig"].hand.closure), index=index, timestamp_s=t_s)

    rig = make_rig(source=render, width=848, height=480)
    holder["rig"] = rig
    world = SqueezeWorld(rig, k_n_per_mm=k_n_per_mm, travel_mm_per_closure=50.0, gap_mm=100.0)
    rig.force = world  # type: ignore[assignment]
    return cell_from_rig(rig), rig, world


def test_image_deformation_measures_the_pads_not_the_travel_model():
    cell, rig, world = image_squeeze_cell(k_n_per_mm=0.5)
    # a wrong travel model (80 mm per closure): the image still sees the true compression
    probe, result = run_probe(cell, rig, world.contact_closure(), deformation="image",
                              travel_mm_per_closure=80.0, resolution_mm=0.1)
    assert probe.status == Status.SUCCESS, probe.feedback_message
    # the synthetic fingers' edges are whole pixels (~0.3 mm at 848 px): a few per cent
    assert result.stiffness_n_per_mm == pytest.approx(0.5, rel=0.1)
    assert result.r2 > 0.95 and result.bound is False


def test_image_deformation_needs_the_fingers_in_view():
    cell, rig, world = squeeze_cell(k_n_per_mm=0.5)  # blank frames: no hand to see
    probe, _result = run_probe(cell, rig, world.contact_closure(), deformation="image")
    assert probe.status == Status.FAILURE
    assert probe.feedback_message == ("stiffness not classified: the pads' gap in the image is not "
                                      "available for every loaded sample")


def test_the_travel_comes_from_the_hand_calibration_else_the_stated_default(tmp_path):
    from vfgrasp_bt.core.calibration import HandCalibration, hand_calibration_to_yaml

    # the world's pads move 150 mm per closure; the calibration says so, the default (60) does not
    (tmp_path / "calibration").mkdir()
    cal = HandCalibration(25.0, 0.0, 0.0, (0.2, 1.0), travel_mm_per_closure=150.0)
    (tmp_path / "calibration" / "lab.hand.yaml").write_text(hand_calibration_to_yaml(cal))
    _cell, rig, world = squeeze_cell(k_n_per_mm=2.0, travel_mm_per_closure=150.0)
    cell = cell_from_rig(rig, "lab", {"_path": str(tmp_path / "lab.yaml"), "cell": "lab"})
    probe, result = run_probe(cell, rig, world.contact_closure())
    assert probe.status == Status.SUCCESS, probe.feedback_message
    assert (result.travel_mm_per_closure, result.travel_from) == (150.0, "hand calibration")
    assert result.stiffness_n_per_mm == pytest.approx(2.0, rel=0.03)
    py_trees.blackboard.Blackboard.clear()
    cell, rig, world = squeeze_cell(k_n_per_mm=2.0, travel_mm_per_closure=150.0)
    probe, result = run_probe(cell, rig, world.contact_closure())
    assert result.travel_from == "default 60 mm (run `vfgrasp calibrate hand`)"
    assert result.stiffness_n_per_mm == pytest.approx(2.0 * 150.0 / 60.0, rel=0.03), "the wrong travel shows"


def test_the_probe_records_its_curve_with_the_fitted_samples_marked():
    cell, rig, world = squeeze_cell(k_n_per_mm=0.5)
    probe, result = run_probe(cell, rig, world.contact_closure())
    assert probe.status == Status.SUCCESS, probe.feedback_message
    curve = result.curve
    assert len(curve) >= result.samples and sum(k for _, _, k in curve) == result.samples
    fitted = [(d, f) for d, f, k in curve if k]
    # the fitted samples follow the known law: F = 0.5 N/mm x deformation + an offset
    slope = (fitted[-1][1] - fitted[0][1]) / (fitted[-1][0] - fitted[0][0])
    assert slope == pytest.approx(0.5, rel=0.05)
    (event,) = [e for e in probe.events if e.kind == "stiffness"]
    assert event.values["curve"] == [list(row) for row in curve] and "offset_n" in event.values


def test_a_refused_probe_records_its_curve_too():
    cell, rig, world = squeeze_cell(law=lambda d: 0.6 if d < 1.0 else 1.0)
    probe, result = run_probe(cell, rig, world.contact_closure(), probe_force_n=10.0)
    assert probe.status == Status.FAILURE
    (event,) = [e for e in probe.events if e.kind == "stiffness_refused"]
    assert event.message == result.refused and event.values["curve"] == [list(row) for row in result.curve]
    assert any(k for _, _, k in result.curve), "the samples the refused fit used are marked"


def test_without_a_contact_closure_the_probe_starts_from_the_present_one():
    cell, rig, world = squeeze_cell(k_n_per_mm=0.5)
    for f in rig.hand.fingers:
        rig.hand.closure[f] = rig.hand.target[f] = world.contact_closure()
    probe = EstimateStiffness(name="probe")
    root = behind_sense(cell, probe)
    for _ in range(300):
        root.tick_once()
        cell.act()
        if probe.status != Status.RUNNING:
            break
    assert probe.status == Status.SUCCESS, probe.feedback_message
    result = py_trees.blackboard.Blackboard.get(K.STIFFNESS)
    assert result.stiffness_n_per_mm == pytest.approx(0.5, rel=0.03)


def test_an_item_the_hand_cannot_tell_from_rigid_is_hard_whatever_its_bound_converts_to():
    # the measured stiffness (0.5 N/mm) is within the hand's spread of the hand's own (0.52 N/mm):
    # k is then a lower bound (0.52 / 0.6 = 0.87 N/mm, E 54 kPa: in the soft band), the class hard
    cell, rig, world = squeeze_cell(k_n_per_mm=0.5)
    probe, result = run_probe(cell, rig, world.contact_closure(), hand_n_per_closure=0.52 * 60, hand_spread=0.6,
                              travel_mm_per_closure=60.0)
    assert probe.status == Status.SUCCESS, probe.feedback_message
    assert result.bound is True and result.modulus_pa < 6.0e4
    assert result.klass == "hard"


def test_a_contact_that_already_presses_is_backed_off_and_the_travel_counts_from_there():
    # the visual contact came late: the pads press the item at the recorded contact closure
    cell, rig, world = squeeze_cell(k_n_per_mm=0.5)
    probe, result = run_probe(cell, rig, world.contact_closure() + 0.02)
    assert probe.status == Status.SUCCESS, probe.feedback_message
    assert result.stiffness_n_per_mm == pytest.approx(0.5, rel=0.05)


def test_image_deformation_is_fitted_from_where_both_pads_press():
    # the right pad feels the item only 1 mm of compression after the left one (an off-centre
    # item pushed across the table by one pad): the gap between the pads is fitted once both load
    cell, rig, world = image_squeeze_cell(k_n_per_mm=0.5)
    both_read = world.read
    seen: list[dict[str, float]] = []

    def lagging() -> dict[str, float]:
        out = both_read()
        out["right"] = 0.5 * max(0.0, world.compression_mm() - 1.0)
        seen.append(dict(out))
        return out

    rig.force = type("Lagging", (), {"read": staticmethod(lagging)})()  # type: ignore[assignment]
    cell.force = rig.force
    probe, result = run_probe(cell, rig, world.contact_closure(), deformation="image", resolution_mm=0.1)
    assert probe.status == Status.SUCCESS, probe.feedback_message
    fitted = [row for row in result.curve if row[2]]
    # the first fitted sample: right >= load_n (0.2 N), so left >= 0.7 N and the mean >= 0.45 N
    assert fitted[0][1] >= 0.45 - 1e-6
    assert result.stiffness_n_per_mm == pytest.approx(0.5, rel=0.15)
    # the probe force counts between the loaded pads: the left pad's head start (0.5 N, 0.25 N of
    # the mean) is added to the 1.5 N at which the probe stops
    assert result.stop.startswith("probe force")
    assert 1.5 + 0.2 < result.peak_force_n < 1.5 + 0.25 + 0.2


def _gaps(monkeypatch, world, gap_of_compression):
    """The pads' gap at the contact as the image would measure it (0.5 mm per px), per compression."""
    def gap(self, frame, obs):
        self.mm_per_px = 0.5
        return gap_of_compression(world.compression_mm())
    monkeypatch.setattr(PadGapGauge, "measure", gap)


def test_a_refused_travel_fit_whose_pads_did_not_close_in_the_image_is_hard(monkeypatch):
    # rigid at first, then the item moves (travel at little force): a poor Hooke's-law fit
    cell, rig, world = squeeze_cell(law=lambda d: min(3.0 * d, 0.6) + 0.05 * d)
    _gaps(monkeypatch, world, lambda compression: 40.0)   # the pads' gap at the contact never closed
    probe, result = run_probe(cell, rig, world.contact_closure(), probe_force_n=1.0, image_check_px=1.0)
    assert probe.status == Status.SUCCESS, probe.feedback_message
    assert result.klass == "hard" and result.bound is True
    # the fingers began to travel at a measured force: the hold stays below it
    assert 0.2 < result.yield_force_n < 1.0
    (event,) = [e for e in probe.take_events() if e.kind == "stiffness_image_check"]
    assert "closed by less than 1 px (0.50 mm) while the force rose" in event.message


def test_a_refused_travel_fit_stands_when_the_image_saw_the_pads_close(monkeypatch):
    cell, rig, world = squeeze_cell(law=lambda d: min(3.0 * d, 0.6) + 0.05 * d)
    _gaps(monkeypatch, world, lambda compression: 40.0 - compression)   # the image sees the compression
    probe, result = run_probe(cell, rig, world.contact_closure(), probe_force_n=1.0, image_check_px=1.0)
    assert probe.status == Status.FAILURE
    assert result.klass is None and result.refused.startswith("poor Hooke's-law fit")


def test_without_the_image_check_the_same_curve_is_refused(monkeypatch):
    cell, rig, world = squeeze_cell(law=lambda d: min(3.0 * d, 0.6) + 0.05 * d)
    _gaps(monkeypatch, world, lambda compression: 40.0)
    probe, result = run_probe(cell, rig, world.contact_closure(), probe_force_n=1.0)
    assert probe.status == Status.FAILURE and result.klass is None
