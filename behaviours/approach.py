"""`approach`: choose how the fingers meet the detected item, from its size in depth.

Where the pads meet an item matters as much as how hard they press: a low, flat convex item (a
curved chip) met above its equator is wedged out of the grip; pre-shaped fingers and a lower hand
meet it under its equator and carry it from below (`vfgrasp_bt.core.preshape` says why and which
items qualify).

The item is measured once, here, against the empty scene (the background was captured at this
pose): its width along the closing axis and its height above the table in the hand frame, through
the cell's `camera_in_hand` mount. That size is kept on the blackboard (`/object/size`) for later
stages (the stiffness probe's contact geometry and mass estimate), since the background no longer
matches the view once the hand has moved. The choice (`/grasp/preshape`) tells `regrasp`, `place`
and `release` to open no further than the pre-shape (wider, the fingertips would push into the
table) and `place` to set the item down at the height it was picked from. An item taller than
`low_below_mm`, not flat, or too wide for the pre-shaped fingers is taken at the grasp pose as it
is. Without a mount or the background's depth the item is not measured and the hand stays where it
is (said so).
"""

from __future__ import annotations

import typing

from py_trees.common import Status

from behaviours._common import closures, settings_of
from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.camera_mount import camera_in_hand_of
from vfgrasp_bt.core.perception.item_size import ItemSize, item_size
from vfgrasp_bt.core.perception.pipeline import Perceiver
from vfgrasp_bt.core.preshape import Preshape, why_not_low

if typing.TYPE_CHECKING:
    from drivers.protocols import Motion


class Approach(AsyncAction):
    """Measure the detected item (width, height) against the empty scene, then either keep the
    grasp pose or pre-shape the fingers and descend for a low, flat item that fits between them."""

    tag = "approach"
    params = (
        Param("low_below_mm", float, 0.0, "mm", (0.0, 200.0),
              "items lower than this are approached low with pre-shaped fingers (0: never)"),
        Param("flat_below", float, 0.6, "1", (0.05, 5.0),
              "... and flatter than this (height / width): the contact normal's slope at a given height above "
              "the equator grows with (width / height)^2, so a flat item is wedged out where a round one holds"),
        Param("preshape_closure", float, 0.13, "1", (0.0, 0.6),
              "the fingers' closure for a low approach (the fingertips lift, the pads tilt inward)"),
        Param("preshape_gap_mm", float, 58.0, "mm", (1.0, 300.0),
              "the fingertips' opening at the pre-shape closure (a hand fact: 58 mm on the simulated T-42 at "
              "0.13)"),
        Param("clearance_mm", float, 5.0, "mm", (0.0, 50.0),
              "room wanted per side between the pre-shaped fingertips and the item"),
        Param("dz_mm", float, -4.0, "mm", (-50.0, 0.0),
              "height change of the low approach from the grasp pose (the pre-shaped fingertips skim the table)"),
        Param("set_down_speed_per_s", float, 0.05, "1/s", (0.0, 2.0),
              "a low-approached item is set down by opening at this speed to the pre-shape (place)"),
        Param("speed_mm_s", float, 60.0, "mm/s", (1.0, 1000.0), "arm speed of the descent"),
        Param("tolerance", float, 0.03, "1", (0.001, 0.5), "closure error counted as pre-shaped"),
        Param("timeout_s", float, 5.0, "s", (0.1, 60.0), "fail when the approach is not done by then"),
    )
    reads = (K.HAND_STATE, K.ARM_STATE)
    optional_reads = (K.CAMERA_FRAME, K.OBJECT_OBS, K.OBJECT_MODEL, K.BACKGROUND, K.PERCEPTION_SETTINGS)
    writes = (K.ITEM_SIZE, K.GRASP_PRESHAPE)
    uses = ("arm", "hand", "camera")
    motion: Motion | None = None

    def start(self) -> Status | None:
        self.motion = None
        self.fingers = tuple(self.require_cell().hand.fingers)
        self.phase = "measure"
        self.feedback_message = "measuring the item"
        # decided in this tick: the stages after it run exactly as without it when the item is not
        # approached low
        return self._choose()

    def _choose(self) -> Status:
        size, why_not = self._measure()
        values: dict[str, typing.Any] = {}
        if size is not None:
            self.write(K.ITEM_SIZE, size)
            values = {"width_mm": round(size.width_mm, 1), "height_mm": round(size.height_mm, 1)}
            p = self.p
            why_not = why_not_low(size, p.low_below_mm, p.flat_below, p.preshape_gap_mm, p.clearance_mm)
        if why_not:
            self._choice(Preshape(), values, f"at the grasp pose: {why_not}")
            return Status.SUCCESS
        assert size is not None
        self._choice(Preshape(True, self.p.preshape_closure, self.p.dz_mm, self.p.set_down_speed_per_s), values,
                     f"low: the item is {size.height_mm:.0f} mm high (under {self.p.low_below_mm:g} mm) and "
                     f"{size.width_mm:.0f} mm wide; fingers pre-shaped to {self.p.preshape_closure:g}, "
                     f"{-self.p.dz_mm:g} mm lower")
        self.require_cell().hand.command(dict.fromkeys(self.fingers, self.p.preshape_closure))
        self.phase = "preshape"
        self.feedback_message = "pre-shaping the fingers"
        return Status.RUNNING

    def _choice(self, choice: Preshape, size: dict[str, float], message: str) -> None:
        self.write(K.GRASP_PRESHAPE, choice)
        self.emit("approach", message, low=choice.low, closure=choice.closure, dz_mm=choice.dz_mm,
                  set_down_speed_per_s=choice.set_down_speed_per_s, **size)

    def _measure(self) -> tuple[ItemSize | None, str]:
        frame, obs, background = self.read(K.CAMERA_FRAME), self.read(K.OBJECT_OBS), self.read(K.BACKGROUND)
        model = self.read(K.OBJECT_MODEL)
        if obs is None and frame is not None and model is not None:
            # just detected: `perceive` observes it from the next frame on; look for it in this one
            obs = Perceiver(settings_of(self)).observe_object(frame, model)
        bg_depth_m = getattr(background, "depth_m", None)
        if frame is None or obs is None or bg_depth_m is None:
            return None, "the item is not measured (no camera frame, object seen or background depth)"
        mount = camera_in_hand_of(self.require_cell().config)
        if mount is None:
            return None, "the item is not measured (the cell config has no camera_in_hand mount)"
        size = item_size(frame, obs.mask, obs.roi, bg_depth_m, mount)
        if size is None or size.height_mm <= 1.0:
            return None, "the item is not measured (too few of its pixels have depth)"
        return size, ""

    def poll(self) -> Status:
        cell = self.require_cell()
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"approach not done within {self.p.timeout_s:g} s ({self.phase})")
        if self.phase == "preshape":
            cell.hand.command(dict.fromkeys(self.fingers, self.p.preshape_closure))
            present = closures(self.read(K.HAND_STATE), self.fingers)
            if all(abs(c - self.p.preshape_closure) <= self.p.tolerance for c in present.values()):
                arm = self.read(K.ARM_STATE)
                self.motion = cell.arm.move_to(arm.pose.offset(dz_mm=self.p.dz_mm), self.p.speed_mm_s)
                self.phase = "descend"
                self.feedback_message = "descending"
            return Status.RUNNING
        assert self.motion is not None
        if self.motion.error is not None:
            return self.fail(f"arm move failed: {self.motion.error}")
        return Status.SUCCESS if self.motion.done() else Status.RUNNING

    def cancel(self) -> None:
        if self.motion is not None:
            self.motion.cancel()

