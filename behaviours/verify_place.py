"""`verify_place`: after the release, rise a little and look: does the item stand where it was set down?"""

from __future__ import annotations

from py_trees.common import Status

from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.camera_mount import camera_in_hand_of
from vfgrasp_bt.core.perception.place_check import (
    ItemSpot,
    PlaceCheckSettings,
    item_spot,
    judge_place,
    to_world,
)
from vfgrasp_bt.core.types import Pose


class VerifyPlace(AsyncAction):
    """Raise the open hand by `rise_mm` and watch the item with the eye-in-hand camera: it must be
    seen below the fingers, within `tolerance_mm` of where it was carried (`place` notes that; seen
    from the place pose just after the release), still, and it must not have moved away after the
    release nor risen with the hand, nor stand lower than where it was as the fingers began to let it
    go (`place` notes that): an item let go above the table fell; nor stand higher than it would
    lying as it was picked: it was set down on its side.
    Fails with the reason otherwise: a run whose item is not where it was put is no success. The
    measurement is `vfgrasp_bt.core.perception.place_check`; it needs the cell's camera mount."""

    tag = "verify_place"
    params = (
        Param("rise_mm", float, 25.0, "mm", (5.0, 200.0), "how far the hand rises before it looks"),
        Param("speed_mm_s", float, 40.0, "mm/s", (1.0, 500.0), "speed of the rise"),
        Param("settle_frames", int, 5, "1", (0, 100), "frames after the rise before the first look"),
        Param("frames", int, 4, "1", (1, 60), "frames the item is watched over"),
        Param("tolerance_mm", float, 12.0, "mm", (1.0, 200.0),
              "farthest the item may stand from where it was carried, seen from the place pose after the release"),
        Param("drift_mm", float, 30.0, "mm", (1.0, 500.0),
              "farthest it may seem to move between the release and the look from above (a view from higher up "
              "sees more of a large item: its centre seems to move)"),
        Param("fall_mm", float, 8.0, "mm", (0.5, 200.0),
              "farthest the item's top may stand below where it was as the fingers began to let it go (`place` "
              "notes that): lower, it was let go above the table and fell"),
        Param("upright_mm", float, 10.0, "mm", (0.5, 500.0),
              "farthest the item's top may stand above where it would lying as it was picked (`place` notes "
              "that from the item's measured size): higher, it was set down on its side"),
        Param("still_mm", float, 3.0, "mm", (0.1, 50.0), "largest movement over the watched frames"),
        Param("timeout_s", float, 10.0, "s", (0.1, 120.0), "fail when the check has not ended by then"),
    )
    reads = (K.ARM_STATE, K.CAMERA_FRAME)
    optional_reads = (K.OBSERVATION, K.PLACE_HELD_AT, K.PLACE_LET_GO_AT, K.PLACE_LYING_TOP)
    uses = ("arm", "camera")

    def start(self) -> Status | None:
        cell = self.require_cell()
        self.motion = None
        self.mount = camera_in_hand_of(cell.config)
        if self.mount is None:
            return self.fail("this cell has no camera_in_hand mount: the place cannot be checked in depth")
        arm = self.read(K.ARM_STATE)
        self.released_at: Pose = arm.pose if arm is not None else cell.arm.pose()
        # without a note from `place`, the item should stand between the pads
        self.held: ItemSpot = self.read(K.PLACE_HELD_AT) or ItemSpot(0.0, 0.0, 0.0, 0.0, 0)
        self.released = self._look(in_world=False)
        self.views: list[ItemSpot | None] = []
        self.frames_after = -1
        self.last_index = None
        self.motion = cell.arm.move_to(self.released_at.offset(dz_mm=self.p.rise_mm), self.p.speed_mm_s)
        self.feedback_message = f"rising {self.p.rise_mm:g} mm to look at the item"
        return None

    def _look(self, in_world: bool = True) -> ItemSpot | None:
        """The item's spot in this frame, in the world or the hand frame (None: not seen or without depth)."""
        frame, obs, arm = self.read(K.CAMERA_FRAME), self.read(K.OBSERVATION), self.read(K.ARM_STATE)
        if frame is None or obs is None or obs.obj is None or arm is None:
            return None
        spot = item_spot(frame, obs.obj, self.mount)
        return to_world(spot, arm.pose) if spot is not None and in_world else spot

    def poll(self) -> Status:
        assert self.motion is not None
        if self.motion.error is not None:
            return self.fail(f"arm move failed: {self.motion.error}")
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"place not checked within {self.p.timeout_s:g} s")
        frame = self.read(K.CAMERA_FRAME)
        if not self.motion.done() or frame is None or frame.index == self.last_index:
            return Status.RUNNING
        self.last_index = frame.index
        self.frames_after += 1
        if self.frames_after < self.p.settle_frames:
            return Status.RUNNING
        self.views.append(self._look())
        if len(self.views) < self.p.frames:
            self.feedback_message = f"watching the item ({len(self.views)}/{self.p.frames})"
            return Status.RUNNING
        p = self.p
        s = PlaceCheckSettings(p.tolerance_mm, p.drift_mm, p.still_mm, p.rise_mm, p.fall_mm, p.upright_mm)
        verdict = judge_place(self.held, self.released, self.released_at, self.views, s, self.read(K.PLACE_LET_GO_AT),
                              self.read(K.PLACE_LYING_TOP))
        if not verdict.ok:
            return self.fail(f"not placed: {verdict.reason}", **verdict.values)
        self.feedback_message = verdict.reason
        self.emit("place_verified", verdict.reason, snapshot=True, **verdict.values)
        return Status.SUCCESS

    def cancel(self) -> None:
        if getattr(self, "motion", None) is not None:
            self.motion.cancel()
