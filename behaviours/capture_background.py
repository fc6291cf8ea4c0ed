"""`capture_background`: average frames of the empty scene into the background model."""

from __future__ import annotations

from py_trees.common import Status

from behaviours._common import settings_of
from behaviours.base import Param, VfBehaviour
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import PerceptionError
from vfgrasp_bt.core.perception.background import BackgroundBuilder


class CaptureBackground(VfBehaviour):
    """Average frames of the empty scene (hand open, no object) into the background model.

    The hand must stay in the pose it will have when the object is detected (the method's
    rule), so this behaviour only watches: it commands nothing.
    """

    tag = "capture_background"
    params = (
        Param("frames", int, 0, "1", (0, 200),
              "frames to average (0: the perception setting background_frames)"),
        Param("settle_frames", int, 2, "1", (0, 100), "frames skipped first (exposure, vibration)"),
    )
    reads = (K.CAMERA_FRAME,)
    optional_reads = (K.PERCEPTION_SETTINGS,)
    writes = (K.BACKGROUND,)
    uses = ("camera",)

    def initialise(self) -> None:
        self.builder = BackgroundBuilder()
        self.seen = 0
        self.last_index: int | None = None

    def update(self) -> Status:
        frame = self.read(K.CAMERA_FRAME)
        if frame is None:
            return self.fail("no camera frame on the blackboard")
        if frame.index == self.last_index:
            return Status.RUNNING
        self.last_index = frame.index
        self.seen += 1
        if self.seen <= self.p.settle_frames:
            self.feedback_message = f"settling ({self.seen}/{self.p.settle_frames})"
            return Status.RUNNING
        try:
            self.builder.add(frame)
        except PerceptionError as e:
            return self.fail(f"background capture: {e}")
        wanted = self.p.frames or settings_of(self).background_frames
        self.feedback_message = f"background {self.builder.count}/{wanted} frames"
        if self.builder.count < wanted:
            return Status.RUNNING
        bg = self.builder.build()
        self.write(K.BACKGROUND, bg)
        self.emit("background", f"captured from {bg.frame_count} frames", frames=bg.frame_count,
                  grey_noise=round(bg.grey_noise, 3), hand_area_px=bg.hand_area_px)
        return Status.SUCCESS
