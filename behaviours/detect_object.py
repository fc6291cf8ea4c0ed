"""`detect_object`: the largest difference contour is the object; its colour model -> blackboard."""

from __future__ import annotations

from py_trees.common import Status

from behaviours._common import settings_of
from behaviours.base import Param, VfBehaviour
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import PerceptionError
from vfgrasp_bt.core.perception.background import detect_object


class DetectObject(VfBehaviour):
    """Find the object as the largest change from the background and learn its colour model
    (HSV clusters) from the pixels inside that contour; fails when nothing is there, when the
    object is smaller than a minimum, or when its colours overlap the hand's."""

    tag = "detect_object"
    params = (
        Param("min_area_px", float, 0.0, "px^2", (0.0, None),
              "smallest object accepted (0: the perception setting min_object_area_px)"),
        Param("attempts", int, 5, "1", (1, 1000), "frames tried before failing"),
    )
    reads = (K.CAMERA_FRAME, K.BACKGROUND)
    optional_reads = (K.PERCEPTION_SETTINGS, K.HAND_OBS)
    writes = (K.OBJECT_MODEL,)
    uses = ("camera",)

    def initialise(self) -> None:
        self.tries = 0
        self.last_index: int | None = None

    def update(self) -> Status:
        frame = self.read(K.CAMERA_FRAME)
        background = self.read(K.BACKGROUND)
        if frame is None or background is None:
            return self.fail("needs a camera frame and a background model")
        if frame.index == self.last_index:
            return Status.RUNNING
        self.last_index = frame.index
        self.tries += 1
        try:
            det = detect_object(background, frame, settings_of(self))
        except PerceptionError as e:
            return self.fail(f"object detection: {e}")
        min_area = self.p.min_area_px
        if det is None or det.area_px < min_area:
            if self.tries < self.p.attempts:
                self.feedback_message = f"no object yet (frame {self.tries}/{self.p.attempts})"
                return Status.RUNNING
            what = "nothing differs from the background" if det is None else \
                f"largest change {det.area_px:.0f} px^2 is below {min_area:g} px^2"
            return self.fail(f"no object found: {what}")
        self.write(K.OBJECT_MODEL, det.model)
        values: dict[str, object] = {"area_px": round(det.area_px), "x_px": round(det.centroid_px[0], 1),
                                     "y_px": round(det.centroid_px[1], 1), "colours": str(det.model)}
        hand = self.read(K.HAND_OBS)
        centre = hand.mean_centroid_px if hand is not None else None
        if centre is not None:
            values["offset_px"] = round(det.centroid_px[0] - centre[0], 1)
        self.emit("object_detected", f"{len(det.model.clusters)} colour cluster(s)", snapshot=True, **values)
        return Status.SUCCESS
