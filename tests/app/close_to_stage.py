"""`close_to`: close both fingers to a closure."""

from py_trees.common import Status

from behaviours.base import Param, VfBehaviour
from vfgrasp_bt.core import keys as K


class CloseTo(VfBehaviour):
    """Close both fingers to `closure`; succeed once the hand is there."""

    tag = "close_to"
    params = (Param("closure", float, 0.5, "1", (0.0, 1.0), "finger closure to reach"),)
    reads = (K.HAND_STATE,)
    uses = ("hand",)

    def update(self) -> Status:
        hand = self.require_cell().hand
        hand.command(dict.fromkeys(hand.fingers, self.p.closure))  # every tick: the limits ramp a command
        state = self.read(K.HAND_STATE)
        done = all(abs(state.closure(f) - self.p.closure) < 0.01 for f in hand.fingers)
        return Status.SUCCESS if done else Status.RUNNING
