"""A bench for stage tests: a mock rig whose camera renders the synthetic eye-in-hand world, and a
root like the runner's (sense, perceive, then the stages under test), ticked in lockstep."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import py_trees
import pytest
from py_trees.common import Status

from behaviours.base import VfBehaviour
from behaviours.perceive import Perceive
from behaviours.sense import Sense
from drivers.cell import Cell
from drivers.mock import MockRig, cell_from_rig, make_rig
from drivers.mock_scene import MockObject, SyntheticWorld, attach_synthetic_scene


@dataclass
class Bench:
    rig: MockRig
    world: SyntheticWorld
    cell: Cell
    root: py_trees.composites.Sequence
    ticks: int = 0

    def tick(self, n: int = 1) -> Status:
        for _ in range(n):
            self.root.tick_once()
            self.cell.act()
            self.ticks += 1
        return self.root.status

    def run(self, max_ticks: int = 600) -> Status:
        """Tick until the stages finish (or `max_ticks`); returns the stages' status."""
        stages = self.root.children[-1]
        for _ in range(max_ticks):
            self.tick()
            if stages.status in (Status.SUCCESS, Status.FAILURE):
                break
        return stages.status

    @staticmethod
    def get(key: str):
        """A blackboard value (None when unset), read past the clients' access rights."""
        try:
            return py_trees.blackboard.Blackboard.get(key)
        except KeyError:
            return None

    def events(self, kind: str | None = None) -> list:
        out = []
        for node in self.root.iterate():
            if isinstance(node, VfBehaviour):
                out += [e for e in node.events if kind is None or e.kind == kind]
        return out


def make_bench(stages: Sequence[py_trees.behaviour.Behaviour] | py_trees.behaviour.Behaviour,
               obj: MockObject | None = None, seed: int = 0, config: dict | None = None) -> Bench:
    rig = make_rig()
    world = attach_synthetic_scene(rig, obj, seed)
    cell = cell_from_rig(rig, config=config)
    if isinstance(stages, py_trees.behaviour.Behaviour):
        tree = stages
    else:
        tree = py_trees.composites.Sequence("stages", memory=True, children=list(stages))
    root = py_trees.composites.Sequence("root", memory=False, children=[Sense(name="sense"),
                                                                       Perceive(name="perceive"), tree])
    for node in root.iterate():
        node.setup(cell=cell)
    rig.camera.start()
    return Bench(rig, world, cell, root)


@pytest.fixture
def bench_factory():
    return make_bench


class ScriptedWorld(SyntheticWorld):
    """The synthetic world plus the effects a stage test needs, scripted per rendered frame:

    - the arm's x travel moves the object the other way in the eye-in-hand image;
    - with `track_arm_y`, the arm's y travel moves an object the hand does not hold down the image
      by as much (a camera looking straight down the hand's -z: image y runs along hand -y);
    - an object squeezed off-centre (|x| > `off_centre_m`) turns by `turn_deg_per_frame`;
    - `slip_px_per_frame` moves a lifted object down in the image (sliding out of the grip)
      until the fingers have been tightened by `slip_stops_at_closure` (None: never stops);
    - `vanish_at_z_mm` removes the object once the arm is that high (lost from view);
    - `table_at_z_mm`: below this arm height the held object rests on the table, and the hand going
      lower pushes it up the image and towards the camera by as much (into the hand);
    - `creep_mm_per_frame`: a lifted object creeps towards the camera (up into the hand) by this much
      every frame;
    - `sink_mm_per_frame`: while the fingers open (the commanded closure below the most since the
      lift), a lifted object moves away from the camera (down out of the hand) by this much every frame.
    """

    def __init__(self, rig: MockRig, obj: MockObject | None = None, seed: int = 0):
        super().__init__(rig, obj, seed)
        self.x0_mm = rig.arm.pose().x_mm
        self.track_arm_y = False
        self.last_arm_y_mm = rig.arm.pose().y_mm
        self.off_centre_m = 0.003
        self.turn_deg_per_frame = 0.0
        self.slip_px_per_frame = 0.0
        self.slip_stops_at_closure: float | None = None
        self.grip_at_lift: float | None = None
        self.vanish_at_z_mm: float | None = None
        self.table_at_z_mm: float | None = None
        self.creep_mm_per_frame = 0.0
        self.sink_mm_per_frame = 0.0
        self.most_closed = 0.0
        self.pushed_m = 0.0
        self.turned_deg = 0.0

    def _update(self) -> None:
        super()._update()
        s = self.state
        if s is None:
            return
        arm = self.rig.arm.pose()
        x_m = self.obj.start.x_m - (arm.x_mm - self.x0_mm) / 1000.0
        angle = s.angle_deg
        if s.squash > 0.0 and abs(x_m) > self.off_centre_m and self.turn_deg_per_frame:
            angle += self.turn_deg_per_frame
            self.turned_deg += self.turn_deg_per_frame
        y_m, z_m = s.y_m, s.z_m
        if self.lifted:
            z_m -= self.creep_mm_per_frame / 1000.0
            closure = max(self.rig.hand.target.values())
            self.most_closed = max(self.most_closed, closure)
            if closure < self.most_closed - 0.01:
                z_m += self.sink_mm_per_frame / 1000.0
        if self.track_arm_y and not self.gripped:
            y_m += (arm.y_mm - self.last_arm_y_mm) / 1000.0
        self.last_arm_y_mm = arm.y_mm
        if self.lifted and self.slip_px_per_frame:
            grip = max(self.rig.hand.target.values())
            if self.grip_at_lift is None:
                self.grip_at_lift = grip
            stop = self.slip_stops_at_closure
            if stop is None or grip < self.grip_at_lift + stop - 1e-9:
                y_m += self.slip_px_per_frame / self.scene.object_scale_px(s)
        if self.table_at_z_mm is not None and self.lifted:
            pushed_m = max(0.0, self.table_at_z_mm - arm.z_mm) / 1000.0
            y_m -= pushed_m - self.pushed_m
            z_m -= pushed_m - self.pushed_m
            self.pushed_m = pushed_m
        self.state = replace(s, x_m=x_m, y_m=y_m, z_m=z_m, angle_deg=angle)
        if self.vanish_at_z_mm is not None and arm.z_mm >= self.vanish_at_z_mm:
            self.state = None


def make_scripted_bench(stages, obj: MockObject | None = None, seed: int = 0, config: dict | None = None) -> Bench:
    bench = make_bench(stages, obj, seed, config)
    world = ScriptedWorld(bench.rig, obj, seed)
    world.attach()
    bench.rig.extras["world"] = world
    bench.world = world
    return bench


class Feed(VfBehaviour):
    """Test helper: ask the feeder for an item at once (what wait_for_object does first)."""

    tag = ""

    def update(self) -> Status:
        self.require_cell().feeder.request_object()
        return Status.SUCCESS
