"""Small test behaviours in their own Registry, so recipe tests do not depend on the real stages."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest
from py_trees.common import Status

from behaviours.base import Param, VfBehaviour
from behaviours.registry import Registry
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.params import param
from vfgrasp_bt.core.types import Pose

HERE = Path(__file__).parent


@dataclass(frozen=True)
class Thresholds:
    ifg1: float = param(2.0, "px", (0, 50), "centroid change")
    ifg2: float = param(6.0, "px", (0, 50), "area change")
    ifg3: float = param(0.8, "1", (0, 1), "flow agreement")
    ifg4: float = param(0.15, "1", (0, 1), "overlap share")


class Scripted(VfBehaviour):
    """Return the statuses of `script` one per tick (R running, S success, F failure), then the last."""

    tag = "scripted"
    params = (Param("script", str, "S", doc="statuses per tick: R, S or F"),)

    def initialise(self) -> None:
        self.i = 0
        self.starts = getattr(self, "starts", 0) + 1

    def update(self) -> Status:
        c = self.p.script[min(self.i, len(self.p.script) - 1)]
        self.i += 1
        return {"R": Status.RUNNING, "S": Status.SUCCESS, "F": Status.FAILURE}[c]


class Succeeds(VfBehaviour):
    """A test behaviour that only declares: every tick it succeeds (subclasses set tag, params, keys)."""

    def update(self) -> Status:
        return Status.SUCCESS


class Capture(VfBehaviour):
    """Learn the background."""

    tag = "capture"
    reads = (K.CAMERA_FRAME,)
    writes = (K.BACKGROUND,)

    def update(self) -> Status:
        self.write(K.BACKGROUND, "bg")
        return Status.SUCCESS


class Detect(VfBehaviour):
    """Find the object's colour model."""

    tag = "detect"
    params = (Param("attempts", int, 5, "1", (1, 100), "frames tried"),)
    reads = (K.BACKGROUND,)
    writes = (K.OBJECT_MODEL,)
    uses = ("camera",)

    def update(self) -> Status:
        self.write(K.OBJECT_MODEL, "model")
        return Status.SUCCESS


class Grip(Succeeds):
    """Squeeze until the grasp indices say stop."""

    tag = "grip"
    params = (
        Param("speed", float, 0.25, "1/s", (0.01, 2.0), "closing speed"),
        Param("force_n", float, 5.0, "N", (0.0, 20.0), "force limit"),
        Param("wait_s", float, 1.0, "s", (0.0, 60.0), "settle time"),
        Param("thresholds", Thresholds, Thresholds(), doc="grasp index thresholds"),
        Param("mode", str, "soft", doc="grip style", choices=("soft", "firm")),
    )
    writes = (K.GRASP_DECISION,)
    uses = ("hand",)


class Watch(Succeeds):
    """Watch the finger contact."""

    tag = "watch"
    reads = (K.CONTACT,)


class Go(Succeeds):
    """Move somewhere."""

    tag = "go"
    params = (Param("to", Pose, doc="target pose"),)
    uses = ("arm",)


class Decide(Succeeds):
    """Use the grasp decision."""

    tag = "decide"
    reads = (K.GRASP_DECISION,)


TEST_BEHAVIOURS = (Scripted, Capture, Detect, Grip, Watch, Go, Decide)


def make_registry() -> Registry:
    reg = Registry()
    for cls in TEST_BEHAVIOURS:
        reg.add(cls, "tests")
    return reg


@pytest.fixture
def reg() -> Registry:
    return make_registry()

