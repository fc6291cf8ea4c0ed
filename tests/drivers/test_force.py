"""Force sources: the current estimator and its calibration file, the tactile seam, the factory."""

from __future__ import annotations

import pytest

from drivers.force import CurrentForceEstimator, MockTactileLink, TactileGripSensor, default_regions, make_force_source
from drivers.mock import make_rig
from vfgrasp_bt.core.calibration import (
    CurrentCalibration,
    calibration_to_yaml,
    fit_current_calibration,
    load_calibration,
)
from vfgrasp_bt.core.errors import CellConfigError, DeviceTimeout
from vfgrasp_bt.core.yamlsafe import load_text

CAL = {f: CurrentCalibration(0.02, 40.0, 5.0, 0.05, 0.04) for f in ("left", "right")}


def test_current_model_with_deadband_and_uncertainty():
    c = CAL["left"]
    assert c.force_n(44.0) == 0.0, "inside the deadband"
    assert c.force_n(140.0) == pytest.approx(2.0)
    assert c.force_n(-140.0) == pytest.approx(2.0), "the sign of the current is the servo's direction"
    assert c.uncertainty_n(2.0) == pytest.approx(0.05 + 0.08)


def test_fit_from_samples():
    currents = [30, 35, 100, 150, 200, 250]
    forces = [0.0, 0.0, 1.2, 2.2, 3.2, 4.2]
    c = fit_current_calibration(currents, forces)
    assert c.gain_n_per_ma == pytest.approx(0.02) and c.offset_ma == pytest.approx(40.0)
    assert c.points == 4 and c.range_ma == (100.0, 250.0)
    with pytest.raises(ValueError, match=r"calibration needs at least 3 samples with force above 0\.2 N, got 1"):
        fit_current_calibration([100, 110], [0.0, 1.0])
    with pytest.raises(ValueError, match=r"force does not rise with current \(slope -0.02 N/mA\)"):
        fit_current_calibration([100, 150, 200], [3.0, 2.0, 1.0])


def test_estimator_reads_the_hand_current():
    rig = make_rig()
    rig.hand.block_at.update(left=0.3, right=0.3)
    rig.hand.target.update(left=0.35, right=0.3)
    est = CurrentForceEstimator(rig.hand, CAL)
    out = est.read()
    # mock current: 30 + 2000 * 0.05 = 130 mA on the left, 30 mA (no push) on the right
    assert out == {"left": pytest.approx(0.02 * 90.0), "right": 0.0}
    assert est.last_uncertainty_n["left"] == pytest.approx(0.05 + 0.04 * 1.8)
    with pytest.raises(ValueError, match="force calibration has no entry for finger\\(s\\) right"):
        CurrentForceEstimator(rig.hand, {"left": CAL["left"]})


def test_calibration_file_round_trip_and_errors(tmp_path):
    path = tmp_path / "cal.yaml"
    path.write_text(calibration_to_yaml(CAL, "cell"))
    assert load_calibration(path)["right"].gain_n_per_ma == pytest.approx(0.02)
    bad = tmp_path / "bad.yaml"
    bad.write_text("force_calibration: 1\nfingers:\n  left: {gain_n_per_ma: -1, offset_ma: 3}\n"
                   "  thumb: {gain_n_per_ma: 1, offset_ma: 0}\n")
    with pytest.raises(CellConfigError) as e:
        load_calibration(bad)
    text = str(e.value)
    assert f"{bad}:3:25 fingers.left.gain_n_per_ma must be a positive number, got -1" in text
    assert f"{bad}:4:3 unknown finger 'thumb'" in text
    assert "fingers: missing 'right'" in text


def test_tactile_sensor_over_a_mock_link():
    regions = default_regions()
    forces = {"left": 2.0, "right": 9.0}
    link = MockTactileLink(lambda: forces, regions, newtons_per_count=0.01)
    sensor = TactileGripSensor(link, regions, {"left": 0.01, "right": 0.01}, max_force_n=7.0)
    out = sensor.read()
    assert link.opened
    assert out["left"] == pytest.approx(2.0, abs=0.1), "8-bit sensels quantise the force"
    assert out["right"] == 7.0 and sensor.saturated == {"left": False, "right": True}
    sensor.close()
    assert not link.opened


def test_tactile_stale_frame_is_a_device_timeout():
    regions = default_regions()
    link = MockTactileLink(lambda: {"left": 1.0, "right": 1.0}, regions, timestamp=lambda: 0.0)
    sensor = TactileGripSensor(link, regions, {"left": 0.01, "right": 0.01}, clock=lambda: 1.0)
    with pytest.raises(DeviceTimeout, match=r"latest grip-sensor frame is 1\.000 s old"):
        sensor.read()


def cfg(text, path="cell.yaml"):
    data = load_text(text, path)
    data["_path"] = path
    return data


def test_factory_picks_the_source(tmp_path):
    rig = make_rig()
    pads = rig.force
    assert make_force_source(cfg("kind: sim\n"), rig.hand, pads) is pads
    assert make_force_source(cfg("kind: sim\n"), rig.hand) is None
    assert make_force_source(cfg("force: {source: none}\n"), rig.hand, pads) is None
    (tmp_path / "cal.yaml").write_text(calibration_to_yaml(CAL, "cell"))
    est = make_force_source(cfg("force: {source: current, calibration: cal.yaml}\n", str(tmp_path / "lab.yaml")),
                            rig.hand)
    assert isinstance(est, CurrentForceEstimator)
    tactile = make_force_source(cfg("force: {source: tactile, link: mock}\n"), rig.hand, pads)
    assert isinstance(tactile, TactileGripSensor)
    rig.hand.block_at.update(left=0.2, right=0.2)
    rig.hand.target.update(left=0.25, right=0.25)
    assert tactile.read()["left"] == pytest.approx(pads.read()["left"], abs=0.1)


@pytest.mark.parametrize(("text", "message"), [
    ("force: {source: pad}\n", "cell.yaml:1:17 force.source must be one of pads, current, tactile, none, got 'pad' "
                               "(did you mean 'pads'?)"),
    ("force: {source: pads}\n", "cell.yaml:1:17 force.source 'pads': this cell has no pad sensors"),
    ("force: {source: current}\n", "cell.yaml:1:8 force.source 'current' needs force.calibration"),
    ("force: {source: current, calibration: nope.yaml}\n", "cell.yaml:1:39 force.calibration: no such file nope.yaml"),
    ("force: {source: tactile, link: nomodule}\n", "cell.yaml:1:32 force.link must be 'mock' or module:Class"),
    ("force: {source: tactile, link: 'no_such_mod:Link'}\n",
     "cell.yaml:1:32 force.link 'no_such_mod:Link' cannot be loaded: No module named 'no_such_mod'"),
    ("force: {source: tactile, newtons_per_count: 0}\n",
     "cell.yaml:1:45 force.newtons_per_count must be a positive number (or one per finger), got 0 for left"),
    ("force: {sourse: pads}\n", "cell.yaml:1:9 unknown key 'force.sourse' (did you mean 'source'?)"),
])
def test_factory_errors_point_at_the_config(text, message):
    rig = make_rig()
    with pytest.raises(CellConfigError) as e:
        make_force_source(cfg(text), rig.hand)
    assert str(e.value).startswith(message)


def test_hand_calibration_round_trips_and_is_found_beside_the_cell(tmp_path):
    from vfgrasp_bt.core.calibration import (
        HandCalibration,
        hand_calibration_for,
        hand_calibration_to_yaml,
        load_hand_calibration,
    )

    cal = HandCalibration(25.9, 92.2, 0.55, (0.2, 1.0), 6, ("toy_cake", "toy_cupcake"))
    (tmp_path / "calibration").mkdir()
    path = tmp_path / "calibration" / "lab.hand.yaml"
    path.write_text(hand_calibration_to_yaml(cal, "test"))
    assert load_hand_calibration(path) == cal
    assert hand_calibration_for({"_path": str(tmp_path / "lab.yaml"), "cell": "lab"}) == cal
    assert hand_calibration_for({"_path": str(tmp_path / "other.yaml"), "cell": "other"}) is None


def test_hand_calibration_errors_name_the_key(tmp_path):
    from vfgrasp_bt.core.calibration import load_hand_calibration

    path = tmp_path / "bad.yaml"
    path.write_text("hand_calibration: 1\nservo_n_per_closure: -1\nhand_n_per_closure: 0\nspread: 0\n")
    with pytest.raises(CellConfigError) as e:
        load_hand_calibration(path)
    assert "servo_n_per_closure must be a positive number, got -1" in str(e.value)


def test_hand_calibration_travel_is_optional_and_round_trips(tmp_path):
    from vfgrasp_bt.core.calibration import HandCalibration, hand_calibration_to_yaml, load_hand_calibration

    old = tmp_path / "old.yaml"  # written before travel_mm_per_closure existed: still format 1
    old.write_text("hand_calibration: 1\nservo_n_per_closure: 25\nhand_n_per_closure: 90\nspread: 0.5\n")
    assert load_hand_calibration(old).travel_mm_per_closure is None
    cal = HandCalibration(25.9, 92.2, 0.55, (0.2, 1.0), 6, ("toy_cake",), travel_mm_per_closure=158.5)
    path = tmp_path / "new.yaml"
    path.write_text(hand_calibration_to_yaml(cal, "test"))
    assert "travel_mm_per_closure: 158.5" in path.read_text()
    assert load_hand_calibration(path) == cal


@pytest.mark.parametrize("value", ["0", "-3", "true", "fast"])
def test_hand_calibration_travel_must_be_positive(tmp_path, value):
    from vfgrasp_bt.core.calibration import load_hand_calibration

    path = tmp_path / "bad.yaml"
    path.write_text("hand_calibration: 1\nservo_n_per_closure: 25\nhand_n_per_closure: 90\nspread: 0.5\n"
                    f"travel_mm_per_closure: {value}\n")
    with pytest.raises(CellConfigError) as e:
        load_hand_calibration(path)
    shown = {"true": "True", "fast": "'fast'"}.get(value, value)
    assert f"bad.yaml:5:24 travel_mm_per_closure must be a positive number (mm), got {shown}" in str(e.value)
