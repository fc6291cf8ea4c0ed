"""The runner's safety contract: every way a run can end leaves the arm stopped, the hand in the
cell's safe state, running behaviours terminated, and a complete run folder."""

from __future__ import annotations

import json
import os
import signal

import py_trees
import pytest
from py_trees.common import Status

from behaviours.base import VfBehaviour
from behaviours.move import Move
from behaviours.release import Release
from drivers.mock import Fault, cell_from_rig, make_rig
from vfgrasp_bt.app.record import read_mcap_topics
from vfgrasp_bt.app.runner import Runner, RunOptions
from vfgrasp_bt.core.errors import DeviceFault
from vfgrasp_bt.core.limits import Limits


class Boom(VfBehaviour):
    """Raises from update after a number of ticks (a bug inside a behaviour)."""

    tag = "boom"

    def __init__(self, after: int = 5, name: str = "boom"):
        super().__init__(name)
        self.after = after
        self.ticks = 0

    def update(self) -> Status:
        self.ticks += 1
        if self.ticks >= self.after:
            raise ZeroDivisionError("behaviour bug")
        return Status.RUNNING


class Recorder(Move):
    """A move that remembers whether terminate/cancel ran."""

    tag = "recorder_move"
    cancelled = 0

    def cancel(self) -> None:
        type(self).cancelled += 1
        super().cancel()


def far_move() -> Recorder:
    return Recorder(name="tree/move", to={"x_mm": 250, "y_mm": 200, "z_mm": 120}, speed_mm_s=20)


def run(tree, rig, tmp_path, **kw):
    cell = cell_from_rig(rig)
    runner = Runner(tree, cell, limits=Limits(), info={"recipe": "test"}, resolved_yaml="recipe: test\n",
                    options=RunOptions(run_dir=tmp_path / "run", quiet=True, **kw))
    return runner.run(), cell


def assert_safe(rig, result):
    assert rig.arm.stops >= 1 and rig.arm.stopped, "arm must be stopped"
    assert rig.hand.mode == "hold", f"hand must hold, is {rig.hand.mode}"
    assert rig.hand.current_limit_ma == 150.0, "hand current must be limited to the safe current"
    assert rig.hand.pending is None, "the safe-state command must have been sent (flushed)"
    d = result.run_dir
    for name in ("summary.json", "events.jsonl", "log.mcap", "recipe.resolved.yaml"):
        assert (d / name).is_file(), f"{name} missing from the run folder"
    summary = json.loads((d / "summary.json").read_text())
    assert summary["safe_state"]["applied"] is True
    assert summary["outcome"] == result.outcome
    topics = read_mcap_topics(d / "log.mcap")
    assert topics.get("/hand/state", 0) > 0 and topics.get("/camera/color", 0) > 0
    return summary


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_mid_run_stops_safely(tmp_path, sig):
    Recorder.cancelled = 0
    rig = make_rig()
    frames = {"n": 0}

    def source(index, t):
        frames["n"] += 1
        if index == 10:
            os.kill(os.getpid(), sig)
        return rig.camera.blank(index, t)

    rig.camera._callable = source
    result, _ = run(py_trees.composites.Sequence("tree", memory=True, children=[far_move()]), rig, tmp_path)
    assert result.outcome == "interrupted"
    assert sig.name in result.reason
    summary = assert_safe(rig, result)
    assert Recorder.cancelled == 1, "the running move must be cancelled by terminate"
    assert "tree/move" in summary["interrupted_behaviours"]
    assert frames["n"] <= 12, "the run must stop within a cycle of the signal"
    assert signal.getsignal(sig) in (signal.default_int_handler, signal.SIG_DFL), "handler restored"


def test_exception_in_behaviour_stops_safely(tmp_path):
    Recorder.cancelled = 0
    rig = make_rig()
    tree = py_trees.composites.Parallel("tree", policy=py_trees.common.ParallelPolicy.SuccessOnAll(),
                                        children=[far_move(), Boom(after=5)])
    result, _ = run(tree, rig, tmp_path)
    assert result.outcome == "error"
    assert "ZeroDivisionError: behaviour bug" in result.reason
    summary = assert_safe(rig, result)
    assert "Traceback" in summary["error_traceback"]
    assert Recorder.cancelled == 1


def test_device_fault_stops_safely(tmp_path):
    rig = make_rig()
    rig.hand.fault = Fault(at_s=0.5, error=DeviceFault("hand/left", "hardware error alert: overload (bit 5)"))
    result, _ = run(py_trees.composites.Sequence("tree", memory=True, children=[far_move()]), rig, tmp_path)
    assert result.outcome == "device_error"
    assert result.reason == "hand/left: hardware error alert: overload (bit 5)"
    assert rig.hand.fault.fired
    assert_safe(rig, result)


def test_camera_timeout_stops_safely(tmp_path):
    rig = make_rig()
    rig.camera.timeout_at_s = 0.4
    result, _ = run(py_trees.composites.Sequence("tree", memory=True, children=[far_move()]), rig, tmp_path)
    assert result.outcome == "device_error"
    assert result.reason.startswith("camera: no frame within")
    assert_safe(rig, result)


def test_failure_reason_and_stage_records(tmp_path):
    rig = make_rig()
    move = Move(name="tree/move", to={"x_mm": 250, "y_mm": 200, "z_mm": 120}, speed_mm_s=20, timeout_s=0.5)
    result, _ = run(py_trees.composites.Sequence("tree", memory=True, children=[move]), rig, tmp_path)
    assert result.outcome == "failure"
    assert result.reason == "tree/move: arm did not arrive within 0.5 s"
    summary = assert_safe(rig, result)
    (stage,) = summary["stages"]
    assert stage["status"] == "failure" and stage["path"] == "tree/move"
    assert stage["first_running_s"] == pytest.approx(1 / 30)


def test_success_and_run_timeout(tmp_path):
    rig = make_rig()
    tree = py_trees.composites.Sequence("tree", memory=True, children=[
        Move(name="tree/move", to={"x_mm": 250, "y_mm": 0, "z_mm": 100}), Release(name="tree/release")])
    result, _ = run(tree, rig, tmp_path)
    assert result.ok and result.summary["failure_reason"] == ""
    assert result.summary["cell_time_s"] > 0
    assert (result.run_dir / result.summary["images"][0]).is_file(), "release snapshot image"

    rig2 = make_rig()
    result2, _ = run(py_trees.composites.Sequence("tree", memory=True, children=[far_move()]), rig2,
                     tmp_path / "b", timeout_s=1.0)
    assert result2.outcome == "timeout"
    assert_safe(rig2, result2)


def test_limits_clamp_commands_below_the_tree(tmp_path):
    rig = make_rig()
    tree = py_trees.composites.Sequence("tree", memory=True, children=[
        Move(name="tree/move", to={"x_mm": 250, "y_mm": 0, "z_mm": 100}, speed_mm_s=900)])
    cell = cell_from_rig(rig)
    runner = Runner(tree, cell, limits=Limits(max_arm_speed_mm_s=50.0), info={"recipe": "t"},
                    options=RunOptions(run_dir=tmp_path / "run", quiet=True))
    result = runner.run()
    assert result.ok
    assert max(speed for _, _, speed in rig.arm.moves) == 50.0
    assert result.summary["limit_clamps"]["arm"] == {"max_arm_speed_mm_s": 1}



def test_the_hand_is_under_the_current_limit_from_connect_and_in_the_safe_state(tmp_path):
    rig = make_rig()
    tree = py_trees.composites.Sequence("tree", memory=True, children=[Boom(after=3, name="tree/boom")])
    cell = cell_from_rig(rig)
    runner = Runner(tree, cell, limits=Limits(max_current_ma=100.0), info={"recipe": "t"},
                    options=RunOptions(run_dir=tmp_path / "run", quiet=True))
    result = runner.run()
    assert result.outcome == "error"
    # the mock hand holds no ceiling of its own: set to the limit before it connects, then the safe
    # state's 150 mA is lowered to the recipe's 100 mA
    assert [c for _, c in rig.hand.current_limits] == [100.0, 100.0]
    assert result.summary["safe_state"]["current_ma"] == 100.0 and result.summary["safe_state"]["applied"]
    assert result.summary["limit_clamps"]["hand"] == {}, "the safe state asks for the lower current itself"
