"""The runner's safety contract: every way a run can end leaves the arm stopped, the hand in the
cell's safe state, running behaviours terminated, and a complete run folder."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import py_trees
import pytest
from mcap.reader import make_reader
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
    before = signal.getsignal(sig)   # a suite started in the background inherits SIGINT ignored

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
    assert signal.getsignal(sig) == before, "handler restored"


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



class CountingVisitor(py_trees.visitors.VisitorBase):
    def __init__(self):
        super().__init__(full=False)
        self.ticks = 0
        self.names: set[str] = set()

    def initialise(self) -> None:
        self.ticks += 1

    def run(self, behaviour) -> None:
        self.names.add(behaviour.name)


def test_users_attach_visitors_and_tick_handlers(tmp_path):
    rig = make_rig()
    seen: list[tuple[str, int]] = []
    visitor = CountingVisitor()
    tree = py_trees.composites.Sequence("tree", memory=True, children=[
        Move(name="tree/move", to={"x_mm": 250, "y_mm": 0, "z_mm": 100})])
    runner = Runner(tree, cell_from_rig(rig), limits=Limits(), info={"recipe": "t"},
                    options=RunOptions(run_dir=tmp_path / "run", quiet=True), visitors=[visitor],
                    pre_tick_handlers=[lambda bt: seen.append(("pre", bt.count))],
                    post_tick_handlers=[lambda bt: seen.append(("post", bt.count))])
    result = runner.run()
    assert result.ok
    n = result.summary["ticks"]
    assert isinstance(runner.bt, py_trees.trees.BehaviourTree) and runner.bt.count == n
    assert seen == [(side, i) for i in range(n) for side in ("pre", "post")]
    assert visitor.ticks == n and {"sense", "perceive", "tree/move"} <= visitor.names


def test_cycle_timing_in_the_summary_and_the_log(tmp_path):
    result, _ = run(py_trees.composites.Sequence("tree", memory=True, children=[
        Move(name="tree/move", to={"x_mm": 250, "y_mm": 0, "z_mm": 100})]), make_rig(), tmp_path)
    timing = result.summary["cycle_timing"]
    steps = ("read", "perceive", "tick", "act", "total")
    assert set(timing) == {"period_ms", "cycles", "overruns", "steps_ms", "series_ms"}
    assert timing["cycles"] == result.summary["ticks"] and timing["period_ms"] == pytest.approx(1000 / 30)
    assert isinstance(timing["overruns"], int) and 0 <= timing["overruns"] <= timing["cycles"]
    assert set(timing["steps_ms"]) == set(steps) == set(timing["series_ms"])
    for s in steps:
        st = timing["steps_ms"][s]
        assert set(st) == {"p50", "p95", "max"} and 0 <= st["p50"] <= st["p95"] <= st["max"]
        assert len(timing["series_ms"][s]) == timing["cycles"]
    series = timing["series_ms"]
    for i in range(timing["cycles"]):
        assert sum(series[s][i] for s in steps[:-1]) == pytest.approx(series["total"][i], abs=1e-3)
    assert timing["overruns"] == sum(t > timing["period_ms"] for t in series["total"])
    with open(result.run_dir / "log.mcap", "rb") as f:
        cycles = [json.loads(m.data) for _s, _c, m in make_reader(f).iter_messages(topics=["/runner/cycle"])]
    assert len(cycles) == timing["cycles"] and [c["tick"] for c in cycles] == list(range(1, len(cycles) + 1))
    assert cycles[3]["total_ms"] == pytest.approx(sum(cycles[3][f"{s}_ms"] for s in steps[:-1]))


def test_every_channel_has_a_well_known_or_described_schema(tmp_path):
    rig = make_rig()
    result, _ = run(py_trees.composites.Sequence("tree", memory=True, children=[
        Move(name="tree/move", to={"x_mm": 250, "y_mm": 0, "z_mm": 100})]), rig, tmp_path)
    with open(result.run_dir / "log.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    assert len(summary.channels) >= 17
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        if schema.encoding == "protobuf":
            assert schema.name.startswith("foxglove.") and channel.message_encoding == "protobuf", channel.topic
            continue
        assert (schema.encoding, channel.message_encoding) == ("jsonschema", "json"), channel.topic
        js = json.loads(schema.data)
        assert js["type"] == "object" and js["title"] and js["description"], channel.topic
        assert {"tick", "cell_time_s"} <= set(js["properties"]), channel.topic
        for name, prop in js["properties"].items():
            assert prop.get("description"), f"{channel.topic}: {name} has no description"
            assert "type" in prop or "anyOf" in prop, f"{channel.topic}: {name} has no type"
    assert "(s)" in json.dumps(json.loads(summary.schemas[next(
        c.schema_id for c in summary.channels.values() if c.topic == "/hand/state")].data))


def test_the_whole_blackboard_and_the_tree_each_tick(tmp_path):
    from vfgrasp_bt.core.keys import Key, register_key

    register_key(Key("/test/plugin_value", "float", "a plugin's key (mm)"))
    try:
        class Writes(VfBehaviour):
            tag = "writes"

            def update(self):
                py_trees.blackboard.Blackboard.set("/test/plugin_value", 4.5)
                return Status.SUCCESS

        tree = py_trees.composites.Sequence("tree", memory=True, children=[
            Writes(name="tree/writes"), Move(name="tree/move", to={"x_mm": 250, "y_mm": 0, "z_mm": 100})])
        result, _ = run(tree, make_rig(), tmp_path)
        with open(result.run_dir / "log.mcap", "rb") as f:
            msgs = [(c.topic, s, json.loads(m.data)) for s, c, m in
                    make_reader(f).iter_messages(topics=["/blackboard", "/tree"])]
    finally:
        from vfgrasp_bt.core import keys

        keys.SCHEMA.pop("/test/plugin_value")
    boards = [d for t, _s, d in msgs if t == "/blackboard"]
    trees = [d for t, _s, d in msgs if t == "/tree"]
    assert len(boards) == len(trees) == result.summary["ticks"]
    last = boards[-1]["values"]
    assert last["/test/plugin_value"] == 4.5
    assert last["/hand/state"]["fingers"]["left"]["closure"] >= 0 and "/camera/frame" in last
    schema = json.loads(next(s for t, s, _d in msgs if t == "/blackboard").data)
    assert schema["properties"]["values"]["properties"]["/test/plugin_value"]["description"].startswith(
        "a plugin's key (mm)")
    nodes = {n["path"]: n for n in trees[-1]["nodes"]}
    assert nodes["tree/move"]["tag"] == "move" and nodes["tree/move"]["status"] == "SUCCESS"
    assert nodes["tree"]["tag"] == "sequence" and nodes["sense"]["tag"] == "sense"
    assert trees[0]["nodes"][0]["path"] == "root" and trees[-1]["status"] == "SUCCESS"


def test_the_safe_state_is_an_event_followed_by_the_hand_state(tmp_path):
    rig = make_rig()
    rig.camera.timeout_at_s = 0.4
    result, _ = run(py_trees.composites.Sequence("tree", memory=True, children=[far_move()]), rig, tmp_path)
    assert result.outcome == "device_error"
    events = [json.loads(x) for x in (result.run_dir / "events.jsonl").read_text().splitlines()]
    assert events[-1]["kind"] == "safe_state" and events[-1]["stage"] == "runner"
    assert events[-1]["message"] == "arm stopped, hand hold at 150 mA" and events[-1]["values"]["applied"] is True
    from drivers.replay import decode_fields

    with open(result.run_dir / "log.mcap", "rb") as f:
        msgs = [(c.topic, s, m) for s, c, m in make_reader(f).iter_messages(topics=["/events", "/hand/state"])]
    (topic, schema, m), (after_topic, _s, after) = msgs[-2:]
    assert topic == "/events" and "safe_state" in decode_fields(schema.name, schema.data, m.data)["message"]
    assert after_topic == "/hand/state" and after.log_time >= m.log_time


def test_a_failed_safe_state_shows_in_the_summary_text(tmp_path):
    from vfgrasp_bt.app.run_summary import summary_text

    rig = make_rig()

    def broken() -> None:
        raise DeviceFault("hand", "no answer")

    rig.hand.hold = broken
    result, _ = run(py_trees.composites.Sequence("tree", memory=True, children=[far_move()]), rig, tmp_path,
                    timeout_s=0.3)
    assert result.summary["safe_state"]["applied"] is False
    text = summary_text(result.summary, result.run_dir)
    assert "SAFE STATE FAILED: could not hold the hand: hand: no answer" in text
    events = [json.loads(x) for x in (result.run_dir / "events.jsonl").read_text().splitlines()]
    assert events[-1]["message"].startswith("FAILED: could not hold the hand")


def test_a_full_disk_ends_the_run_in_the_safe_state(tmp_path, monkeypatch):
    calls = {"n": 0}
    real = os.posix_fallocate

    def fallocate(fd, offset, length):
        calls["n"] += 1
        if calls["n"] > 3:  # the reserve and the journal's first extensions, then the disk is full
            raise OSError(errno.ENOSPC, "No space left on device")
        real(fd, offset, length)

    monkeypatch.setattr(os, "posix_fallocate", fallocate)
    rig = make_rig()
    result, _ = run(py_trees.composites.Sequence("tree", memory=True, children=[far_move()]), rig, tmp_path)
    assert result.outcome == "record_error"
    assert result.reason.startswith("disk full: writing ") and result.reason.endswith(
        "log.mcap: No space left on device")
    summary = assert_safe(rig, result)
    assert summary["failure_reason"] == result.reason


def test_a_killed_run_leaves_a_readable_log_and_lists_as_incomplete(tmp_path, capsys):
    recipe = tmp_path / "long.yaml"
    recipe.write_text("recipe: long\nversion: 1\ntree:\n  move: {to: {x_mm: 0, y_mm: 300, z_mm: 100}, "
                      "speed_mm_s: 1}\n")
    runs = tmp_path / "runs"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    proc = subprocess.Popen([sys.executable, "-m", "vfgrasp_bt.app.cli", "run", str(recipe), "--cell", "mock",
                             "--run-dir", str(runs / "killed"), "--timeout-s", "1000"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        for line in proc.stderr:  # progress: wait until the move has run a while
            if "moving to" in line:
                break
        summary = runs / "killed" / "summary.json"
        while json.loads(summary.read_text()).get("ticks", 0) < 30:
            proc.stderr.readline() if proc.poll() is None else pytest.fail("the run ended by itself")
    finally:
        proc.kill()
        proc.wait()
    with open(runs / "killed" / "log.mcap", "rb") as f:
        topics = {c.topic for _s, c, _m in make_reader(f).iter_messages()}
    assert {"/camera/color", "/tree", "/blackboard", "/hand/state"} <= topics
    from vfgrasp_bt.app import cli

    capsys.readouterr()
    assert cli.main(["runs", str(runs), "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    assert row["run"] == "killed" and row["outcome"] == "incomplete" and "process ended" in row["reason"]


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
