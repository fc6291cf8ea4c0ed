"""drivers.testing.conformance: the mock cell passes; deliberately broken drivers fail with the right text."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pytest

from drivers import make_cell
from drivers.mock import ManualClock, MockArm, MockCamera, MockHand, MockMotion, cell_from_rig, make_rig
from drivers.testing.conformance import (
    ConformanceError,
    check_arm,
    check_camera,
    check_cell,
    check_force,
    check_hand,
)
from vfgrasp_bt.core.types import Frame, HandState, Pose


def problems(excinfo: pytest.ExceptionInfo[ConformanceError]) -> list[str]:
    return excinfo.value.problems


def hand_rig() -> tuple[ManualClock, MockHand, object]:
    clock = ManualClock()
    hand = MockHand(clock)

    def advance() -> None:
        clock.advance(1 / 30)
        hand.step(1 / 30)

    return clock, hand, advance


def test_mock_cell_passes_check_cell():
    cell = make_cell("mock")
    check_cell(cell)
    assert cell.clock.now() > 1.0


def test_rig_cell_passes_and_the_checks_pass_individually():
    rig = make_rig(width=64, height=48)
    check_cell(cell_from_rig(rig))
    clock, hand, advance = hand_rig()
    check_hand(hand, advance)
    arm = MockArm(clock)
    check_arm(arm, lambda: (clock.advance(0.05), arm.step(0.05)))
    check_camera(MockCamera(ManualClock()))
    check_force(rig.force)


def test_error_message_lists_every_problem():
    e = ConformanceError("hand X", ["first", "second"])
    assert str(e) == "hand X fails conformance:\n  - first\n  - second"
    assert isinstance(e, AssertionError)


class WrongFingers(MockHand):
    fingers = ("thumb", "index")


def test_wrong_finger_names():
    clock = ManualClock()
    hand = WrongFingers(clock)
    hand.closure = dict.fromkeys(hand.fingers, 0.0)
    hand.target = dict.fromkeys(hand.fingers, 0.0)
    hand.block_at = dict.fromkeys(hand.fingers)
    with pytest.raises(ConformanceError) as e:
        check_hand(hand, lambda: (clock.advance(1 / 30), hand.step(1 / 30)))
    assert e.value.device == "hand WrongFingers"
    assert problems(e) == ["fingers must be ('left', 'right'), got ('thumb', 'index')"]


class IgnoresCommands(MockHand):
    def command(self, closure: Mapping[str, float]) -> None:
        pass


def test_hand_that_ignores_commands():
    clock = ManualClock()
    hand = IgnoresCommands(clock)
    with pytest.raises(ConformanceError) as e:
        check_hand(hand, lambda: (clock.advance(1 / 30), hand.step(1 / 30)), steps=40)
    assert len(problems(e)) == 1
    assert problems(e)[0].startswith("fingers did not close towards {'left': 0.3, 'right': 0.3} (at ")


class DriftsOnHold(MockHand):
    def hold(self) -> None:  # claims to hold but keeps closing
        self.mode = "hold"


def test_hand_that_does_not_hold():
    clock = ManualClock()
    hand = DriftsOnHold(clock, speed_per_s=3.0, time_constant_s=0.01)
    hand.block_at = {"left": None, "right": None}
    with pytest.raises(ConformanceError) as e:
        check_hand(hand, lambda: (clock.advance(1 / 30), hand.step(1 / 30)))
    assert [p.split(" (")[0] for p in problems(e)] == ["left: hold() did not keep the closure",
                                                       "right: hold() did not keep the closure"]


class BadState(MockHand):
    def state(self) -> HandState:
        s = super().state()
        return HandState({"left": s.fingers["left"]}, s.timestamp_s)


def test_hand_state_missing_a_finger():
    clock = ManualClock()
    hand = BadState(clock)
    with pytest.raises(ConformanceError) as e:  # was a KeyError from inside the checker
        check_hand(hand, lambda: (clock.advance(1 / 30), hand.step(1 / 30)))
    assert problems(e) == ["state() must report every finger of ('left', 'right'), got ('left',)"]


class NeverArrives(MockArm):
    def step(self, dt_s: float) -> None:
        pass


def test_arm_that_never_arrives():
    clock = ManualClock()
    arm = NeverArrives(clock, home=Pose(250.0, 0.0, 120.0))
    with pytest.raises(ConformanceError) as e:
        check_arm(arm, lambda: clock.advance(0.05), steps=50)
    assert problems(e) == [
        "move to Pose(x_mm=250.0, y_mm=0.0, z_mm=140.0, r_deg=0.0) not done after 50 cycles "
        "(at Pose(x_mm=250.0, y_mm=0.0, z_mm=120.0, r_deg=0.0))"]


class IgnoresStop(MockArm):
    def stop(self) -> None:
        self.stops += 1


def test_arm_that_ignores_stop():
    clock = ManualClock()
    arm = IgnoresStop(clock)
    with pytest.raises(ConformanceError) as e:
        check_arm(arm, lambda: (clock.advance(0.01), arm.step(0.01)))
    found = problems(e)
    assert found[0].startswith("arm kept moving after stop() (Pose(")
    assert found[1:] == ["a stopped move must report done or an error", "arm state still MOVING after stop()"]


class ArrivesWithError(MockArm):
    def move_to(self, pose: Pose, speed_mm_s: float, accel_mm_s2: float | None = None) -> MockMotion:
        m = super().move_to(pose.offset(dx_mm=5.0), speed_mm_s, accel_mm_s2)
        m.error = "servo alarm"
        return m


def test_arm_that_arrives_in_the_wrong_place_with_an_error():
    clock = ManualClock()
    arm = ArrivesWithError(clock, home=Pose(0.0, 0.0, 100.0))
    with pytest.raises(ConformanceError) as e:
        check_arm(arm, lambda: (clock.advance(0.05), arm.step(0.05)))
    assert problems(e)[:2] == [
        "move finished with error servo alarm",
        "arrived at Pose(x_mm=5.0, y_mm=0.0, z_mm=120.0, r_deg=0.0), target Pose(x_mm=0.0, y_mm=0.0, "
        "z_mm=120.0, r_deg=0.0)"]


def frames(timestamps: list[float], depth_dtype: type = np.uint16, color_dtype: type = np.uint8) -> list[Frame]:
    cam = MockCamera(ManualClock(), width=32, height=24)
    out = []
    for i, t in enumerate(timestamps):
        f = cam.blank(i, t)
        out.append(Frame(f.color_bgr.astype(color_dtype), f.depth.astype(depth_dtype), f.depth_scale_m,
                         f.intrinsics, t, i))
    return out


def test_camera_with_decreasing_timestamps():
    cam = MockCamera(ManualClock(), frames([1.0, 0.5, 0.6]), width=32, height=24)
    with pytest.raises(ConformanceError) as e:
        check_camera(cam)
    assert problems(e) == ["timestamp did not increase (1.0 -> 0.5)"]
    assert not cam.running  # stopped even on failure


def test_camera_with_repeated_index():
    fs = frames([0.1, 0.2, 0.3])
    fs[2] = Frame(fs[2].color_bgr, fs[2].depth, 1e-4, fs[2].intrinsics, 0.3, 1)
    with pytest.raises(ConformanceError) as e:
        check_camera(MockCamera(ManualClock(), fs, width=32, height=24))
    assert problems(e) == ["frame index did not increase (1 -> 1)"]


def test_camera_with_wrong_dtypes():
    cam = MockCamera(ManualClock(), frames([0.1, 0.2, 0.3], depth_dtype=np.float32, color_dtype=np.float64),
                     width=32, height=24)
    with pytest.raises(ConformanceError) as e:
        check_camera(cam, frames=1)
    assert problems(e) == ["frame 0: colour must be (H, W, 3) uint8 BGR",
                           "frame 0: depth must be (H, W) uint16 matching colour, got float32 (24, 32)"]


def test_camera_with_bad_scale_intrinsics_and_timestamp():
    f = frames([0.1])[0]
    small = MockCamera(ManualClock(), width=16, height=12).intrinsics
    bad = Frame(f.color_bgr, f.depth, 0.5, small, float("nan"), 0)
    with pytest.raises(ConformanceError) as e:
        check_camera(MockCamera(ManualClock(), [bad], width=32, height=24), frames=1)
    assert problems(e) == ["frame 0: depth scale 0.5 m is implausible",
                           "frame 0: intrinsics 16x12 != image 32x24",
                           "frame 0: timestamp is not finite"]


def test_camera_returning_something_else():
    class NotFrames(MockCamera):
        def read(self, timeout_s: float):  # type: ignore[override]
            return "a frame"

    with pytest.raises(ConformanceError) as e:  # was an AttributeError from inside the checker
        check_camera(NotFrames(ManualClock()), frames=2)
    assert problems(e) == ["frame 0 is str, not Frame", "frame 1 is str, not Frame"]


def test_force_sensor_problems():
    class BadForce:
        def read(self) -> dict[str, float]:
            return {"left": -3.0, "right": float("nan")}

    class WrongKeys:
        def read(self) -> dict[str, float]:
            return {"left": 1.0}

    with pytest.raises(ConformanceError) as e:
        check_force(BadForce())
    assert problems(e) == ["left: force -3.0 N is not a finite float >= 0",
                           "right: force nan N is not a finite float >= 0"]
    with pytest.raises(ConformanceError) as e:
        check_force(WrongKeys())
    assert problems(e) == ["read() must give one value per finger, got {'left': 1.0}"]


def test_cell_whose_clock_does_not_advance():
    rig = make_rig(width=32, height=24)
    cell = cell_from_rig(rig)
    cell.camera = MockCamera(ManualClock(), width=32, height=24)  # a camera on another clock
    with pytest.raises(ConformanceError) as e:
        check_cell(cell)
    assert str(e.value) == "cell mock fails conformance:\n  - the clock did not advance with a camera read"
