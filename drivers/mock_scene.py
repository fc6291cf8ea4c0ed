"""A 2D fake world over the synthetic eye-in-hand scene, for behaviour tests and offline demos.

Not physics: just enough cause and effect for the visual method to see something real. The
object appears on `feeder.request_object()`, blocks each finger at the closure where the image
shows contact, squashes (and bulges over the fingers) when the fingers close past contact by up
to `compliance` closure, rides with the hand while both fingers hold it, and falls out of view
when the arm moves up without a grip. Ground truth: dropped, max squash, damaged.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from drivers.cell import TruthSource
from drivers.mock import MockRig
from vfgrasp_bt.core.perception.synthetic import ObjectSpec, ObjectState, SyntheticScene
from vfgrasp_bt.core.types import Frame


@dataclass
class MockObject:
    spec: ObjectSpec = field(default_factory=ObjectSpec)
    start: ObjectState = field(default_factory=ObjectState)
    max_squash: float = 0.5       # squash at full compression
    damage_squash: float = 0.35   # squash beyond which the object counts as damaged


class SyntheticWorld(TruthSource):
    def __init__(self, rig: MockRig, obj: MockObject | None = None, seed: int = 0):
        self.rig = rig
        self.obj = obj or MockObject()
        cam = rig.camera.intrinsics
        self.scene = SyntheticScene(cam.width, cam.height, seed=seed, obj=self.obj.spec)
        self.state: ObjectState | None = None
        self.pick_z_mm: float | None = None
        self.gripped = False
        self.dropped = False
        self.lifted = False
        self.max_squash = 0.0

    def attach(self) -> None:
        rig = self.rig
        rig.feeder.on_request = self.place
        rig.feeder.on_remove = self.remove
        rig.camera._callable = self.render
        rig.camera._intrinsics = self.scene.intrinsics

    def place(self) -> None:
        self.state = self.obj.start
        self.pick_z_mm = self.rig.arm.pose().z_mm
        self.dropped = False

    def remove(self) -> None:
        self.state = None
        for f in self.rig.hand.fingers:
            self.rig.hand.block_at[f] = None

    def _update(self) -> None:
        hand, s = self.rig.hand, self.state
        if s is None:
            return
        c0 = self.scene.contact_closure(replace(s, squash=0.0))
        c_full = self.scene.contact_closure(replace(s, squash=self.obj.max_squash))
        for f in hand.fingers:
            hand.block_at[f] = None if self.dropped else c_full
        if self.dropped:
            return
        mean = sum(hand.closure[f] for f in hand.fingers) / len(hand.fingers)
        squash = self._squash_at(s, mean) if mean > c0 else 0.0
        self.max_squash = max(self.max_squash, squash)
        self.gripped = all(hand.closure[f] >= c0 - 0.005 for f in hand.fingers)
        dz_mm = self.rig.arm.pose().z_mm - (self.pick_z_mm or 0.0)
        if dz_mm > 2.0:
            if self.gripped:
                self.lifted = True
            else:
                self.dropped = True
        self.state = replace(s, squash=squash)
        if self.dropped:
            self.state = replace(s, y_m=s.y_m + 0.2, squash=0.0)

    def _squash_at(self, s: ObjectState, closure: float) -> float:
        """The squash at which the image shows contact at `closure` (bisection; monotonic)."""
        lo, hi = 0.0, self.obj.max_squash
        for _ in range(20):
            mid = 0.5 * (lo + hi)
            if self.scene.contact_closure(replace(s, squash=mid)) < closure:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    def render(self, index: int, t_s: float) -> Frame:
        self._update()
        return self.scene.render(dict(self.rig.hand.closure), self.state, index=index, timestamp_s=t_s)

    def ground_truth(self) -> dict[str, Any]:
        return {"object_present": self.state is not None, "lifted": self.lifted, "dropped": self.dropped,
                "max_squash": round(self.max_squash, 4),
                "damaged": self.max_squash > self.obj.damage_squash}


def attach_synthetic_scene(rig: MockRig, obj: MockObject | None = None, seed: int = 0) -> SyntheticWorld:
    world = SyntheticWorld(rig, obj, seed)
    world.attach()
    rig.extras["world"] = world
    return world
