"""`sense`: the implicit first child of every tree: read the camera and the device states."""

from __future__ import annotations

from py_trees.common import Status

from behaviours.base import Param, VfBehaviour
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.types import PerFinger


class Sense(VfBehaviour):
    """Read the next camera frame and the hand, arm and force states onto the blackboard."""

    tag = "sense"
    params = (Param("frame_timeout_s", float, 1.0, "s", (0.01, 30.0),
                    "longest wait for a camera frame before the run stops with a device error"),)
    writes = (K.CAMERA_FRAME, K.HAND_STATE, K.ARM_STATE, K.FORCE_N, K.CLOCK_S)
    uses = ("camera", "hand", "arm", "force")

    def update(self) -> Status:
        cell = self.require_cell()
        # Device errors propagate: the runner stops the run and applies the safe state.
        frame = cell.camera.read(self.p.frame_timeout_s)
        self.write(K.CAMERA_FRAME, frame)
        self.write(K.HAND_STATE, cell.hand.state())
        self.write(K.ARM_STATE, cell.arm.state())
        self.write(K.FORCE_N, PerFinger(cell.force.read()) if cell.force is not None else None)
        self.write(K.CLOCK_S, cell.clock.now())
        return Status.SUCCESS
