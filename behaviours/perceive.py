"""`perceive`: the implicit second child of every tree: hand, object and contact from this frame."""

from __future__ import annotations

from typing import Any

from py_trees.common import Status

from behaviours._common import as_settings
from behaviours.base import Param, VfBehaviour
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.pipeline import Perceiver


class Perceive(VfBehaviour):
    """Segment the hand and (once its colour model is known) the object; compute contact."""

    tag = "perceive"
    params = (Param("settings", Any, None,
                    doc="perception settings (the recipe's `perception:` section; the runner sets it)"),)
    reads = (K.CAMERA_FRAME,)
    optional_reads = (K.OBJECT_MODEL,)
    writes = (K.HAND_OBS, K.OBJECT_OBS, K.CONTACT, K.OBSERVATION, K.PERCEPTION_SETTINGS)
    uses = ("camera",)

    def __init__(self, name: str | None = None, **params: Any):
        super().__init__(name, **params)
        self.settings = as_settings(self.p.settings)
        self.perceiver = Perceiver(self.settings)
        self._model: Any = None

    def update(self) -> Status:
        frame = self.read(K.CAMERA_FRAME)
        self.write(K.PERCEPTION_SETTINGS, self.settings)
        if frame is None:
            return self.fail("no camera frame on the blackboard (is `sense` first?)")
        model = self.read(K.OBJECT_MODEL)
        if model is not self._model:
            # a new colour model (first detection or a regrasp): last frame's regions mean nothing
            self.perceiver.reset()
            self._model = model
        obs = self.perceiver.observe(frame, model)
        self.write(K.OBSERVATION, obs)
        self.write(K.HAND_OBS, obs.hand)
        self.write(K.OBJECT_OBS, obs.obj)
        self.write(K.CONTACT, obs.contact)
        return Status.SUCCESS
