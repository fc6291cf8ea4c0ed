"""drivers.cell: cell configs, the factory, the safe state and the behaviours' view of a cell."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from drivers import cell as cellmod
from drivers.cell import CELLS_DIR, Cell, SafeState, load_cell_config, make_cell, parse_safe_state
from drivers.guard import GuardedHand
from drivers.mock import ManualClock, MockArm, MockCamera, MockHand, cell_from_rig, make_rig
from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import CellConfigError, Location
from vfgrasp_bt.core.limits import Limits
from vfgrasp_bt.core.yamlsafe import check_keys

KINDS = ", ".join(cellmod.KINDS)


def write(tmp_path: Path, text: str, name: str = "lab.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def messages(e: pytest.ExceptionInfo) -> list[str]:
    return [str(p) for p in e.value.problems]


def test_load_builtin_mock():
    cfg = load_cell_config("mock")
    assert isinstance(cfg, yamlsafe.LocDict)
    assert cfg["kind"] == "mock"
    assert cfg["cell"] == "mock"
    assert Path(cfg["_path"]) == CELLS_DIR / "mock.yaml"
    assert cfg["camera"] == {"width": 424, "height": 240, "fps": 30}
    assert cfg.value_loc("kind").line == 3


def test_unknown_cell_name_suggests_the_near_miss():
    names = sorted(p.stem for p in CELLS_DIR.glob("*.yaml"))
    with pytest.raises(CellConfigError) as e:
        load_cell_config("mokc")
    assert messages(e) == [f"mokc no such cell config (did you mean 'mock'?); built-in cells: {', '.join(names)}"]
    with pytest.raises(CellConfigError) as e:
        load_cell_config("zzzzzz")
    assert messages(e) == [f"zzzzzz no such cell config; built-in cells: {', '.join(names)}"]


def test_missing_yaml_path(tmp_path):
    with pytest.raises(CellConfigError) as e:
        load_cell_config(tmp_path / "lab.yaml")
    assert messages(e) == [f"{tmp_path / 'lab.yaml'} file not found"]


BAD_CELL_FILES = [
    ("kind: mock\nkind: sim\n", ["{p}:2:1 duplicate key 'kind' (first at line 1)"], ["kind"]),
    ("- kind: mock\n", ["{p} a cell config must be a mapping"], [""]),
    ("description: x\nkind: mokc\n", [f"{{p}}:2:7 'kind' must be one of {KINDS}, got 'mokc' (did you mean 'mock'?)"],
     ["kind"]),
    ("description: x\n", [f"{{p}}:1:1 'kind' must be one of {KINDS}, got None"], ["kind"]),
    ("kind: mock\ncamera:\n  widht: 64\n  fps: 0\n  height: 2.5\nsafe_stat: {}\n",
     ["{p}:3:3 unknown key 'camera.widht' (did you mean 'width'?)",
      "{p}:4:8 camera.fps must be a positive number, got 0",
      "{p}:5:11 camera.height must be a positive integer, got 2.5",
      "{p}:6:1 unknown key 'safe_stat' (did you mean 'safe_state'?)"],
     ["camera.widht", "camera.fps", "camera.height", "safe_stat"]),
    ("kind: mock\ncamera: 30\n", ["{p}:2:9 camera must be a mapping, got 30"], ["camera"]),
    ("kind: mock\nsafe_state:\n  hand: squeeze\n  current_ma: -5\n  curent_ma: 3\n",
     ["{p}:3:9 safe_state.hand must be one of hold, open, relax, got 'squeeze'",
      "{p}:4:15 safe_state.current_ma must be a positive number (mA), got -5",
      "{p}:5:3 unknown key 'safe_state.curent_ma' (did you mean 'current_ma'?)"],
     ["safe_state.hand", "safe_state.current_ma", "safe_state.curent_ma"]),
    ("kind: mock\nsafe_state: {current_ma: true}\n",
     ["{p}:2:26 safe_state.current_ma must be a positive number (mA), got True"], ["safe_state.current_ma"]),
    ("kind: mock\nsafe_state: open\n", ["{p}:2:13 safe_state must be a mapping"], ["safe_state"]),
]


@pytest.mark.parametrize(("text", "expected", "keys"), BAD_CELL_FILES)
def test_a_bad_cell_file_is_refused_with_every_problem_located(tmp_path, text, expected, keys):
    p = write(tmp_path, text)
    with pytest.raises(CellConfigError) as e:
        make_cell(p)
    assert messages(e) == [m.format(p=p) for m in expected]
    assert [pr.key for pr in e.value.problems] == keys


def test_cell_name_defaults_to_the_file_stem(tmp_path):
    cfg = load_cell_config(write(tmp_path, "kind: mock\n", "bench3.yaml"))
    assert cfg["cell"] == "bench3"
    assert make_cell(cfg).name == "bench3"
    assert load_cell_config(write(tmp_path, "kind: mock\ncell: left\n"))["cell"] == "left"


def test_make_cell_from_name_path_and_mapping(tmp_path):
    by_name = make_cell("mock")
    assert by_name.name == "mock"
    assert by_name.safe_state == SafeState("hold", 150.0)
    by_path = make_cell(write(tmp_path, "kind: mock\ncamera: {width: 64, height: 48, fps: 10}\n"))
    assert by_path.camera.intrinsics.width == 64 and by_path.camera.intrinsics.height == 48
    by_map = make_cell({"kind": "mock", "cell": "m2"})
    assert by_map.name == "m2"


def test_extends_merges_mappings_key_by_key_and_the_top_wins(tmp_path):
    write(tmp_path, "kind: mock\ndescription: base\ncamera: {width: 64, height: 48, fps: 10}\n"
                    "safe_state: {hand: open}\n", "base.yaml")
    p = write(tmp_path, "extends: base.yaml\ncamera: {fps: 30}\nsafe_state: {current_ma: 90}\n")
    cfg = load_cell_config(p)
    assert dict(cfg) == {"kind": "mock", "description": "base", "camera": {"width": 64, "height": 48, "fps": 30},
                         "safe_state": {"hand": "open", "current_ma": 90}, "cell": "lab", "_path": str(p)}
    assert str(cfg.value_loc("kind")) == f"{tmp_path / 'base.yaml'}:1:7"
    assert str(cfg["camera"].value_loc("width")) == f"{tmp_path / 'base.yaml'}:3:17"
    assert str(cfg["camera"].value_loc("fps")) == f"{p}:2:15"
    assert make_cell(p).camera.intrinsics.width == 64


def test_a_problem_in_an_inherited_value_names_the_file_that_set_it(tmp_path):
    base = write(tmp_path, "kind: mokc\ncamera: {width: 0}\n", "base.yaml")
    p = write(tmp_path, "extends: base.yaml\n")
    with pytest.raises(CellConfigError) as e:
        make_cell(p)
    assert messages(e) == [f"{base}:1:7 'kind' must be one of {KINDS}, got 'mokc' (did you mean 'mock'?)"]
    write(tmp_path, "kind: mock\ncamera: {width: 0}\n", "base.yaml")
    with pytest.raises(CellConfigError) as e:
        make_cell(p)
    assert messages(e) == [f"{base}:2:17 camera.width must be a positive integer, got 0"]


def test_extends_is_relative_to_the_extending_file_and_chains(tmp_path):
    (tmp_path / "cells").mkdir()
    (tmp_path / "lab").mkdir()
    write(tmp_path, "kind: mock\ncell: a-base\n", "cells/base.yaml")
    write(tmp_path, "extends: ../cells/base.yaml\ncamera: {fps: 10}\n", "lab/mid.yaml")
    p = write(tmp_path, "extends: lab/mid.yaml\n", "top.yaml")
    cfg = load_cell_config(p)
    assert (cfg["kind"], cfg["camera"], cfg["cell"]) == ("mock", {"fps": 10}, "top")
    assert "extends" not in cfg


def test_a_missing_base_and_a_cycle_are_named_at_the_extends(tmp_path):
    p = write(tmp_path, "kind: mock\nextends: nowhere.yaml\n")
    with pytest.raises(CellConfigError) as e:
        load_cell_config(p)
    assert messages(e) == [f"{p}:2:10 extends: no such cell config {tmp_path / 'nowhere.yaml'}"]
    a = write(tmp_path, "extends: b.yaml\n", "a.yaml")
    b = write(tmp_path, "extends: a.yaml\nkind: mock\n", "b.yaml")
    with pytest.raises(CellConfigError) as e:
        load_cell_config(a)
    assert messages(e) == [f"{b}:1:10 extends cycle: {a} -> {b} -> {a}"]
    with pytest.raises(CellConfigError) as e:
        load_cell_config(write(tmp_path, "extends: [a.yaml]\n", "c.yaml"))
    assert messages(e) == [f"{tmp_path / 'c.yaml'}:1:10 extends must be the path of a cell config (text), "
                           "got ['a.yaml']"]


def test_sim_848_is_the_sim_cell_with_its_three_keys():
    sim, fine = load_cell_config("sim"), load_cell_config("sim_848")
    differ = {k for k in set(sim) | set(fine) if sim.get(k) != fine.get(k)}
    assert differ == {"description", "resolution", "flex_min_vertices", "contact_floor_mass_g", "cell", "_path"}
    assert (fine["resolution"], fine["flex_min_vertices"], fine["contact_floor_mass_g"]) == ("848x480", 6, 10)
    assert Path(fine.value_loc("fps").file) == CELLS_DIR / "sim.yaml"


def test_parse_safe_state_values_and_defaults(tmp_path):
    cfg = load_cell_config(write(tmp_path, "kind: mock\nsafe_state: {hand: relax, current_ma: 80}\n"))
    assert parse_safe_state(cfg) == SafeState("relax", 80.0)
    assert parse_safe_state(load_cell_config(write(tmp_path, "kind: mock\n"))) == SafeState()
    assert make_cell(write(tmp_path, "kind: mock\nsafe_state: {hand: open}\n")).safe_state.hand == "open"


def test_check_keys():
    cfg = yamlsafe.load_text("kind: mock\nfsp: 3\n_private: 1\n", "c.yaml")
    assert [str(p) for p in check_keys(cfg, ("kind", "fps"), "c.yaml")] == [
        "c.yaml:2:1 unknown key 'fsp' (did you mean 'fps'?)"]
    plain = check_keys({"zz": 1, "kind": 2}, ["kind"], "c.yaml", "camera.")
    assert [str(p) for p in plain] == ["c.yaml unknown key 'camera.zz'"]
    assert plain[0].key == "camera.zz" and plain[0].location == Location("c.yaml")
    assert check_keys({}, (), "c.yaml") == []


class Recorder:
    """A hand and arm whose calls are logged; `fail` names calls that raise."""

    fingers = ("left", "right")

    def __init__(self, log: list[str], fail: set[str]):
        self.log = log
        self.fail = fail

    def _call(self, name: str, *args: object) -> None:
        self.log.append(name)
        if name in self.fail:
            raise OSError(f"{name} link down")

    def stop(self) -> None:
        self._call("arm.stop")

    def set_current_limit_ma(self, current_ma: float) -> None:
        self._call(f"hand.limit {current_ma:g}")

    def hold(self) -> None:
        self._call("hand.hold")

    def open(self) -> None:
        self._call("hand.open")

    def flush(self) -> None:
        self._call("hand.flush")

    def close(self) -> None:
        self._call("close")


def recorder_cell(fail: set[str], safe: SafeState | None = None) -> tuple[Cell, list[str]]:
    log: list[str] = []
    dev = Recorder(log, fail)
    clock = ManualClock()
    return Cell("rec", MockCamera(clock), dev, dev, clock, safe_state=safe or SafeState()), log  # type: ignore[arg-type]


def test_make_safe_all_steps_in_order():
    cell, log = recorder_cell(set(), SafeState("open", 90.0))
    assert cell.make_safe() == []
    assert log == ["arm.stop", "hand.limit 90", "hand.open", "hand.flush"]


def test_make_safe_tries_every_step_when_one_raises():
    cell, log = recorder_cell({"arm.stop", "hand.hold"})
    problems = cell.make_safe()
    assert log == ["arm.stop", "hand.limit 150", "hand.hold", "hand.flush"]
    assert problems == ["could not stop the arm: arm.stop link down", "could not hold the hand: hand.hold link down"]


def test_make_safe_when_the_hand_lacks_the_safe_action():
    # The action used to be looked up before any step ran: a missing method skipped even arm.stop.
    cell, log = recorder_cell(set(), SafeState("relax", 150.0))
    problems = cell.make_safe()
    assert log == ["arm.stop", "hand.limit 150", "hand.flush"]
    assert len(problems) == 1 and problems[0].startswith("could not relax the hand: ")


def test_make_safe_on_the_mock_cell_stops_the_arm_and_holds():
    rig = make_rig()
    cell = cell_from_rig(rig)
    cell.connect()
    rig.hand.command({"left": 0.5, "right": 0.5})
    rig.hand.flush()
    rig.arm.move_to(rig.arm.pose().offset(dz_mm=50), 50.0)
    for _ in range(5):
        cell.camera.read(1.0)
    assert cell.make_safe() == []
    assert rig.arm.stopped and rig.arm.stops == 1
    assert rig.hand.mode == "hold"
    assert rig.hand.current_limit_ma == 150.0
    assert rig.hand.target == rig.hand.closure  # holds where it is


def test_for_behaviours_drops_truth_only():
    rig = make_rig()
    cell = cell_from_rig(rig)
    assert cell.truth is not None
    view = cell.for_behaviours()
    assert view.truth is None
    assert cell.truth is not None  # the original keeps it
    assert (view.name, view.camera, view.hand, view.arm, view.clock, view.force, view.feeder, view.safe_state) == (
        cell.name, cell.camera, cell.hand, cell.arm, cell.clock, cell.force, cell.feeder, cell.safe_state)
    assert cell.truth.ground_truth()["object_present"] is False


def test_connect_and_close_every_device_even_when_one_fails():
    clock = ManualClock()
    hand, arm, cam = MockHand(clock), MockArm(clock), MockCamera(clock)
    closed: list[str] = []

    def bad_closer() -> None:
        raise OSError("port gone")

    cell = Cell("m", cam, hand, arm, clock, closers=[bad_closer, lambda: closed.append("extra")])
    cell.connect()
    assert hand.connected and arm.connected and cam.running
    hand.close = bad_closer  # type: ignore[method-assign]
    cell.close()
    assert not cam.running and not arm.connected and closed == ["extra"]


def test_kinds_table():
    assert {"mock", "sim", "hardware"} <= set(cellmod.KINDS)
    assert cellmod.SAFE_HAND_ACTIONS == ("hold", "open", "relax")


def test_make_safe_never_raises_the_current_above_the_recipe_limit():
    cell, log = recorder_cell(set(), SafeState("hold", 150.0))
    assert cell.make_safe(max_current_ma=100.0) == []
    assert log == ["arm.stop", "hand.limit 100", "hand.hold", "hand.flush"]
    assert cell.safe_current_ma(100.0) == 100.0 and cell.safe_current_ma(700.0) == 150.0
    assert cell.safe_current_ma() == 150.0


def test_make_safe_on_the_guarded_view_is_clamped_by_the_guard_too():
    rig = make_rig()
    cell = cell_from_rig(rig)
    guarded = GuardedHand(cell.hand, Limits(max_current_ma=120.0, min_closure=0.2), cell.clock)
    view = replace(cell, hand=guarded, safe_state=SafeState("open", 150.0))
    view.connect()
    assert view.make_safe() == []
    assert rig.hand.current_limit_ma == 120.0 and guarded.clamps == {"max_current_ma": 1, "min_closure": 1}
    assert rig.hand.target == {"left": 0.2, "right": 0.2}, "the safe open stops at min_closure"
