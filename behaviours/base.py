"""Base classes for every stage: static declarations, blackboard access, outcome events.

Lifecycle (py_trees): `__init__` takes configuration only and touches no hardware, so a tree can
be built, validated and rendered offline; `setup(cell=...)` acquires the drivers; `initialise`
takes baselines when the behaviour starts; `update` decides; `terminate` cancels what is running
(it never sets `self.status`).
"""

from __future__ import annotations

import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import py_trees
from py_trees.common import Access, Status

from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import ParameterError, did_you_mean
from vfgrasp_bt.core.params import REQUIRED, Param

if typing.TYPE_CHECKING:
    from drivers.protocols import CellView


@dataclass(frozen=True)
class Event:
    """Something a behaviour wants in the run record: a decision, a detection, a failure reason.

    `snapshot=True` asks the runner to save an overlay image of the current frame.
    """

    time_s: float
    stage: str
    kind: str
    message: str = ""
    values: Mapping[str, Any] = field(default_factory=dict)
    snapshot: bool = False


KINDS = ("action", "condition")


class Params:
    """Resolved parameter values, read as attributes (`self.p.speed`)."""

    def __init__(self, values: Mapping[str, Any]):
        self.__dict__.update(values)

    def as_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)

    def __repr__(self) -> str:
        return f"Params({self.__dict__})"


class VfBehaviour(py_trees.behaviour.Behaviour):
    """A stage with declared parameters and blackboard keys.

    Subclasses set `tag` (the recipe name), `params`, `reads`, `writes` and optionally
    `optional_reads` (keys used when present, not required upstream). `kind` is "condition" for a
    stage that only checks (it commands no device and writes no key), "action" otherwise; the
    BehaviorTree.CPP export (Groot2) shows it.
    """

    tag: ClassVar[str] = ""
    kind: ClassVar[str] = "action"
    params: ClassVar[tuple[Param, ...]] = ()
    reads: ClassVar[tuple[str, ...]] = ()
    optional_reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ()
    uses: ClassVar[tuple[str, ...]] = ()  # devices used, for docs: camera, hand, arm, force, feeder

    def __init__(self, name: str | None = None, **params: Any):
        super().__init__(name or self.tag or type(self).__name__)
        self.p = Params(self.resolve_params(params))
        self.bb = self.attach_blackboard_client(name=self.name)
        for key in (*self.reads, *self.optional_reads):
            if key not in self.writes:
                self.bb.register_key(key=key, access=Access.READ)
        for key in self.writes:
            self.bb.register_key(key=key, access=Access.WRITE)
        self.cell: CellView | None = None
        self.events: list[Event] = []
        self.started_s: float | None = None

    @classmethod
    def summary(cls) -> str:
        """The docstring's first paragraph on one line (it may wrap over several lines)."""
        first = (cls.__doc__ or "").strip().split("\n\n")[0]
        return " ".join(line.strip() for line in first.splitlines())

    @classmethod
    def param_map(cls) -> dict[str, Param]:
        return {p.name: p for p in cls.params}

    @classmethod
    def resolve_params(cls, given: Mapping[str, Any]) -> dict[str, Any]:
        """Check given values against the declarations and fill defaults (raises ParameterError)."""
        decl = cls.param_map()
        for k in given:
            if k not in decl:
                raise ParameterError(k, f"unknown parameter '{k}' for '{cls.tag}'{did_you_mean(k, decl)}")
        out: dict[str, Any] = {}
        for name, p in decl.items():
            if name in given and given[name] is None and p.default is None:
                out[name] = None  # an optional value left unset (the builder passes defaults back in)
            elif name in given:
                out[name] = p.coerce(given[name])
            elif p.required:
                raise ParameterError(name, f"missing required parameter '{name}' for '{cls.tag}'")
            else:
                out[name] = p.default
        return out

    # lifecycle -------------------------------------------------------------------------------
    def setup(self, **kwargs: Any) -> None:
        """Acquire the cell (`setup(cell=...)`); subclasses call super() then check devices."""
        self.cell = kwargs.get("cell")

    def require_cell(self) -> CellView:
        if self.cell is None:
            raise RuntimeError(f"{self.name}: setup(cell=...) was not called")
        return self.cell

    def now(self) -> float:
        return self.require_cell().clock.now()

    # blackboard ------------------------------------------------------------------------------
    def read(self, key: str, default: Any = None) -> Any:
        try:
            return self.bb.get(key)
        except KeyError:
            return default

    def write(self, key: str, value: Any) -> None:
        self.bb.set(key, value, overwrite=True)

    # record ----------------------------------------------------------------------------------
    def emit(self, kind: str, message: str = "", snapshot: bool = False, **values: Any) -> None:
        t = self.now() if self.cell is not None else 0.0
        self.events.append(Event(t, self.name, kind, message, values, snapshot))

    def fail(self, reason: str, **values: Any) -> Status:
        """Say why in feedback_message and the record, and return FAILURE."""
        self.feedback_message = reason
        self.emit("failure", reason, **values)
        return Status.FAILURE

    def take_events(self) -> list[Event]:
        ev, self.events = self.events, []
        return ev


class AsyncAction(VfBehaviour):
    """An action that runs over many ticks: `start` once, `poll` every tick, `cancel` when
    interrupted or failed, so cancel-on-interrupt cannot be forgotten.
    """

    def initialise(self) -> None:
        self._started = False
        self.started_s = self.now() if self.cell is not None else None

    def update(self) -> Status:
        if not self._started:
            self._started = True
            status = self.start()
            if status is not None and status != Status.RUNNING:
                return status
        return self.poll()

    def terminate(self, new_status: Status) -> None:
        if getattr(self, "_started", False) and new_status in (Status.INVALID, Status.FAILURE):
            self.cancel()
        self._started = False

    def elapsed_s(self) -> float:
        return self.now() - (self.started_s or 0.0)

    def start(self) -> Status | None:
        """Issue the command; return a status to finish at once, or None to keep polling."""
        raise NotImplementedError

    def poll(self) -> Status:
        raise NotImplementedError

    def cancel(self) -> None:
        """Stop what `start` began (default: nothing to undo)."""


def check_declarations(cls: type[VfBehaviour]) -> list[str]:
    """Problems in a class's declarations (unknown keys, missing docs); used by the registry."""
    problems = []
    for key in (*cls.reads, *cls.optional_reads, *cls.writes):
        if key not in K.SCHEMA:
            problems.append(f"{cls.__name__}: blackboard key {key} is not in the schema "
                            "(vfgrasp_bt.core.keys.register_key)")
    for p in cls.params:
        if not p.doc:
            problems.append(f"{cls.__name__}.{p.name}: parameter has no doc")
        if not p.required and p.default is not None:
            try:
                p.coerce(p.default)
            except (ParameterError, TypeError) as e:
                problems.append(f"{cls.__name__}.{p.name}: the default {p.default!r} is not valid: {e}")
    if not cls.tag:
        problems.append(f"{cls.__name__}: no tag")
    if cls.kind not in KINDS:
        problems.append(f"{cls.__name__}: kind {cls.kind!r} is not one of {', '.join(KINDS)}")
    elif cls.kind == "condition" and cls.writes:
        problems.append(f"{cls.__name__}: a condition only checks, it writes no key (writes {list(cls.writes)})")
    return problems


__all__ = ["REQUIRED", "AsyncAction", "Event", "Param", "Params", "VfBehaviour"]
