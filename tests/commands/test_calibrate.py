"""`vfgrasp calibrate force`: the procedure on the mock cell, the file it writes, its errors."""

from __future__ import annotations

import pytest

from drivers.force import CurrentForceEstimator, load_calibration
from drivers.mock import cell_from_rig, make_rig
from vfgrasp_bt.cli import main
from vfgrasp_bt.commands.calibrate import calibrate_force
from vfgrasp_bt.errors import CellConfigError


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
    from drivers.force import calibration_to_yaml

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
