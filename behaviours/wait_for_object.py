"""`wait_for_object`: ask the feeder for the next item and wait until it shows, settled."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours._common import settings_of
from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import PerceptionError
from vfgrasp_bt.core.perception.background import find_change


class WaitForObject(AsyncAction):
    """Request an item from the cell's feeder, then wait until the background difference shows
    an object that has stopped moving; fails after a timeout. Only the change from the background
    is looked for here; `detect_object` then learns the item's colours."""

    tag = "wait_for_object"
    params = (
        Param("request", bool, True, doc="ask the cell's feeder (conveyor, operator, simulator) for an item"),
        Param("stable_frames", int, 3, "1", (1, 100), "frames in a row the object must be seen still"),
        Param("still_px", float, 1.5, "px", (0.0, 100.0), "largest centroid motion per frame counted as still"),
        Param("timeout_s", float, 30.0, "s", (0.1, 3600.0), "fail when no settled object by then"),
    )
    reads = (K.CAMERA_FRAME, K.BACKGROUND)
    optional_reads = (K.PERCEPTION_SETTINGS,)
    writes = (K.OBJECT_PRESENT,)
    uses = ("camera", "feeder")

    def start(self) -> Status | None:
        self.write(K.OBJECT_PRESENT, False)
        self.still = 0
        self.last: tuple[float, float] | None = None
        self.last_index: int | None = None
        feeder = self.require_cell().feeder
        if self.p.request and feeder is not None:
            feeder.request_object()
            self.feedback_message = "item requested from the feeder"
        else:
            self.feedback_message = "waiting for an item"
        return None

    def poll(self) -> Status:
        frame = self.read(K.CAMERA_FRAME)
        background = self.read(K.BACKGROUND)
        if frame is not None and background is not None and frame.index != self.last_index:
            self.last_index = frame.index
            try:
                det = find_change(background, frame, settings_of(self))
            except PerceptionError as e:
                return self.fail(f"object detection: {e}")
            if det is None:
                self.still, self.last = 0, None
            else:
                moved = math.dist(det.centroid_px, self.last) if self.last is not None else math.inf
                self.still = self.still + 1 if moved <= self.p.still_px else 1
                self.last = det.centroid_px
                self.feedback_message = f"object seen, still for {self.still}/{self.p.stable_frames} frames"
                if self.still >= self.p.stable_frames:
                    self.write(K.OBJECT_PRESENT, True)
                    self.emit("object_present", "an item is in front of the background",
                              area_px=round(det.area_px), x_px=round(det.centroid_px[0], 1),
                              y_px=round(det.centroid_px[1], 1))
                    return Status.SUCCESS
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"no settled object within {self.p.timeout_s:g} s")
        return Status.RUNNING
