"""base: declared params resolved at construction, blackboard access, summary, async actions."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from behaviours.base import AsyncAction, Param, VfBehaviour
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import ParameterError


class Two(VfBehaviour):
    """Do two things: this summary
    wraps over two lines.

    Details follow.
    """

    tag = "two"
    params = (Param("speed", float, 0.5, "1/s", (0, 1), "speed"), Param("n", int, doc="count"))
    reads = (K.BACKGROUND,)
    writes = (K.OBJECT_MODEL,)

    def update(self) -> Status:
        return Status.SUCCESS


def test_summary_is_the_first_paragraph_on_one_line():
    assert Two.summary() == "Do two things: this summary wraps over two lines."


def test_params_are_resolved_and_checked():
    b = Two(n=3)
    assert (b.p.speed, b.p.n, b.name) == (0.5, 3, "two")
    with pytest.raises(ParameterError, match=r"missing required parameter 'n' for 'two'"):
        Two()
    with pytest.raises(ParameterError, match=r"unknown parameter 'sped' for 'two' \(did you mean 'speed'\?\)"):
        Two(n=1, sped=1)


def test_blackboard_access_follows_the_declarations():
    b = Two(name="x", n=1)
    assert b.read(K.BACKGROUND, "none") == "none"
    b.write(K.OBJECT_MODEL, "m")
    assert b.read(K.OBJECT_MODEL) == "m"
    with pytest.raises(AttributeError):
        b.bb.set(K.BACKGROUND, "bg")


class Act(AsyncAction):
    """Act."""

    tag = "act"

    def start(self):
        self.cancelled = False
        return None

    def poll(self):
        return Status.RUNNING

    def cancel(self):
        self.cancelled = True


def test_async_action_cancels_when_interrupted():
    a = Act()
    a.tick_once()
    assert a.status == Status.RUNNING
    a.stop(Status.INVALID)
    assert a.cancelled


def test_kind_is_action_unless_a_stage_only_checks():
    from behaviours.base import check_declarations
    from behaviours.registry import default_registry

    reg = default_registry()
    assert sorted(t for t in reg.tags() if reg.get(t).kind == "condition") == ["grip_force_reached", "hold_feasible"]
    assert reg.get("squeeze").kind == "action"

    class Odd(VfBehaviour):
        """Odd."""

        tag = "odd"
        kind = "decorator"

    class Writes(VfBehaviour):
        """A condition that writes."""

        tag = "writes"
        kind = "condition"
        writes = (K.GRASP_DECISION,)

    assert check_declarations(Odd) == ["Odd: kind 'decorator' is not one of action, condition"]
    assert check_declarations(Writes) == [
        "Writes: a condition only checks, it writes no key (writes ['/grasp/decision'])"]
