"""`release`: open the fingers and wait until they are open."""

from __future__ import annotations

from py_trees.common import Status

from behaviours._common import preshape_closure
from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K


class Release(AsyncAction):
    """Open both fingers to a closure and succeed once they get there; after a low `approach` no
    further than its pre-shape (opening wider would push the fingertips into the table)."""

    tag = "release"
    params = (
        Param("closure", float, 0.0, "1", (0.0, 1.0), "finger closure to open to (0 = fully open)"),
        Param("tolerance", float, 0.03, "1", (0.001, 0.5), "closure error counted as arrived"),
        Param("timeout_s", float, 3.0, "s", (0.1, 60.0), "fail when the fingers have not opened by then"),
    )
    reads = (K.HAND_STATE,)
    optional_reads = (K.GRASP_PRESHAPE,)
    uses = ("hand", "feeder")

    def start(self) -> Status | None:
        hand = self.require_cell().hand
        self.closure = max(self.p.closure, preshape_closure(self.read(K.GRASP_PRESHAPE)))
        hand.command(dict.fromkeys(hand.fingers, self.closure))
        self.emit("release", "opening the fingers", snapshot=True)
        return None

    def poll(self) -> Status:
        state = self.read(K.HAND_STATE)
        hand = self.require_cell().hand
        hand.command(dict.fromkeys(hand.fingers, self.closure))
        if state is not None and all(abs(state.closure(f) - self.closure) <= self.p.tolerance
                                     for f in hand.fingers):
            return Status.SUCCESS
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"fingers not open within {self.p.timeout_s:g} s")
        return Status.RUNNING
