"""`vfgrasp calibrate force`: the procedure on the mock cell, the file it writes, its errors."""

from __future__ import annotations

import pytest

from drivers.force import CurrentForceEstimator
from drivers.mock import cell_from_rig, make_rig
from vfgrasp_bt.app.cli import main
from vfgrasp_bt.app.commands.calibrate import calibrate_force
from vfgrasp_bt.core.calibration import load_calibration
from vfgrasp_bt.core.errors import CellConfigError


def mock_cell_with_item(block=0.4):
    rig = make_rig()
    rig.feeder.on_request = lambda: rig.hand.block_at.update(left=block, right=block)
    return cell_from_rig(rig), rig


def test_procedure_recovers_the_mock_current_model():
    cell, rig = mock_cell_with_item()
    cal, samples = calibrate_force(cell, cell.force.read, steps=8, step=0.005, settle_s=0.1)
    # mock: current = 30 + 2000 (target - block) mA, force = 40 (target - block) N
    for c in cal.values():
        assert c.gain_n_per_ma == pytest.approx(0.02, rel=1e-6)
        assert c.offset_ma == pytest.approx(30.0, abs=1e-3)
        assert c.sigma_n < 1e-6 and c.points == 9
    assert len(samples) == 18
    assert rig.hand.target == {"left": 0.0, "right": 0.0}, "the hand is opened at the end"
    assert rig.feeder.requests == 1


def test_estimator_from_the_written_file_reads_the_reference_force(tmp_path):
    from vfgrasp_bt.core.calibration import calibration_to_yaml

    cell, rig = mock_cell_with_item()
    cal, _ = calibrate_force(cell, cell.force.read, steps=6, step=0.005, settle_s=0.1)
    path = tmp_path / "cal.yaml"
    path.write_text(calibration_to_yaml(cal, "cell"))
    est = CurrentForceEstimator(rig.hand, load_calibration(path))
    rig.hand.target.update(left=0.45, right=0.43)
    assert est.read() == pytest.approx(cell.force.read(), abs=1e-4)


def test_no_item_between_the_pads_is_a_clear_error():
    cell, _ = mock_cell_with_item()
    cell.feeder.on_request = None
    with pytest.raises(CellConfigError, match=r"no force on the left, right finger up to closure 0\.95: is the "
                                              r"calibration item between the pads"):
        calibrate_force(cell, cell.force.read, steps=2, settle_s=0.05)


def test_cli_reports_the_problem_without_a_traceback(capsys, tmp_path):
    # the mock cell's feeder places nothing: the command must say so in one line
    assert main(["calibrate", "force", "--cell", "mock", "--out", str(tmp_path / "c.yaml"), "--steps", "2"]) == 1
    err = capsys.readouterr().err
    assert "error: calibration no force on the left, right finger up to closure 0.95" in err
    assert "Traceback" not in err


# --- fingertip travel (`vfgrasp calibrate hand`, first part) ---------------------------------------

def synthetic_hand_rig(tip_stops_at=1.0):
    """A mock rig whose camera renders the synthetic hand at the mock hand's present closures:
    each pad moves 50 mm per unit closure (open half gap 50 mm, closed 0) at 0.135 m depth; the
    pads stop at `tip_stops_at` while the joints close on (a finger wrapping round an item)."""
    from vfgrasp_bt.core.perception.synthetic import SyntheticScene

    scene = SyntheticScene(width=424, height=240, seed=3, color_noise=0, depth_noise_units=0)
    rig = make_rig()

    def render(index, t):
        return scene.render({f: min(c, tip_stops_at) for f, c in rig.hand.closure.items()}, None, index, t)

    rig.camera._callable = render
    return rig, scene


def test_travel_trial_recovers_the_synthetic_hands_travel():
    from vfgrasp_bt.app.commands.calibrate import travel_trial

    rig, _scene = synthetic_hand_rig()
    fit = travel_trial(cell_from_rig(rig), settle_s=0.2)
    # 50 mm per closure by construction; pixels round the rectangles' edges (a pixel: 0.63 mm at 0.135 m)
    assert fit.travel_mm_per_closure == pytest.approx(50.0, rel=0.02)
    assert fit.residual_mm < 0.5
    assert fit.points == 25 and fit.closure_range[1] == pytest.approx(0.6, abs=0.01)
    assert rig.hand.target == {"left": 0.0, "right": 0.0}, "the hand is opened at the end"
    assert rig.feeder.requests == 0, "the travel is measured on the empty hand"


def test_travel_trial_stops_before_the_pads_meet():
    from vfgrasp_bt.app.commands.calibrate import travel_trial

    rig, _scene = synthetic_hand_rig()
    fit = travel_trial(cell_from_rig(rig), settle_s=0.2, max_closure=0.95, min_gap_mm=30.0)
    # gap = 100 mm * (1 - c): under 30 mm from c = 0.7 on
    assert fit.closure_range[1] < 0.7 and fit.travel_mm_per_closure == pytest.approx(50.0, rel=0.02)


def test_travel_trial_refuses_pads_stopped_by_an_item():
    from vfgrasp_bt.app.commands.calibrate import travel_trial

    rig, _scene = synthetic_hand_rig(tip_stops_at=0.3)
    with pytest.raises(CellConfigError, match=r"^calibration travel: the gap is not linear in the closure "
                                              r"\(residual \d+\.\d\d mm over a \d+\.\d mm change\): is something "
                                              r"between the pads\?$"):
        travel_trial(cell_from_rig(rig), settle_s=0.2)


def test_travel_trial_without_the_pads_in_view_is_a_clear_error():
    from vfgrasp_bt.app.commands.calibrate import travel_trial

    rig = make_rig()  # blank frames: no hand in the image
    with pytest.raises(CellConfigError, match=r"^calibration travel: the camera does not see both pads \(with "
                                              r"depth\) with the hand open$"):
        travel_trial(cell_from_rig(rig), settle_s=0.1)


def test_fit_travel_refusals():
    from vfgrasp_bt.app.commands.calibrate import fit_travel

    fit = fit_travel([0.0, 0.1, 0.2, 0.3], [100.0, 84.0, 68.0, 52.0])
    assert fit.travel_mm_per_closure == pytest.approx(160.0) and fit.residual_mm == pytest.approx(0.0, abs=1e-9)
    assert fit.closure_range == (0.0, 0.15)
    with pytest.raises(CellConfigError, match=r"travel: only 3 gap samples \(need 4\): are both fingers in the "
                                              r"camera's view\?"):
        fit_travel([0.0, 0.1, 0.2], [100.0, 90.0, 80.0])
    with pytest.raises(CellConfigError, match=r"travel: the gap between the pads did not shrink as the fingers "
                                              r"closed: is something between the pads\?"):
        fit_travel([0.0, 0.1, 0.2, 0.3], [50.0, 50.0, 50.0, 50.0])


def test_combine_hand_trials_takes_the_median_travel():
    from vfgrasp_bt.app.commands.calibrate import HandTrial, TravelFit, combine_hand_trials

    trials = [HandTrial(25.0, 90.0, 5), HandTrial(27.0, 100.0, 5)]
    travels = [TravelFit(v, 0.1, 8, (0.0, 0.2)) for v in (180.0, 186.0, 184.0)]
    assert combine_hand_trials(trials, travels=travels).travel_mm_per_closure == 184.0
    assert combine_hand_trials(trials).travel_mm_per_closure is None
