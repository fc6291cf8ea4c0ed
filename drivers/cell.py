"""The `Cell` bundles a cell's devices and clock; `make_cell` is the one place that picks
implementations, from a cell config YAML (`drivers/cells/*.yaml`).

A config names its `kind`; each kind maps to a factory `module:function` taking the validated
config mapping. Kinds: `mock` (unit tests), `sim` (MuJoCo), `hardware` (real devices, each with its
own `driver`).
"""

from __future__ import annotations

import importlib
import logging
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from drivers.protocols import Arm, Camera, Clock, Feeder, ForceSensor, Hand
from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import CellConfigError, FileProblem, Location, Problem, did_you_mean
from vfgrasp_bt.core.yamlsafe import check_keys

log = logging.getLogger(__name__)

CELLS_DIR = Path(__file__).parent / "cells"

KINDS: dict[str, str] = {
    "mock": "drivers.mock:make_mock_cell",
    "sim": "drivers.sim.cell:make_sim_cell",
    "hardware": "drivers.hardware:make_hardware_cell",
    "replay": "drivers.replay:make_replay_cell",
}

SAFE_HAND_ACTIONS = ("hold", "open", "relax")


@dataclass(frozen=True)
class SafeState:
    """What the hand does when a run stops abnormally: hold at limited current by default."""

    hand: str = "hold"
    current_ma: float = 150.0


class TruthSource:
    """Ground truth a simulated cell can give the runner and tests (never the behaviours)."""

    def ground_truth(self) -> dict[str, Any]:
        return {}


@dataclass
class Cell:
    name: str
    camera: Camera
    hand: Hand
    arm: Arm
    clock: Clock
    force: ForceSensor | None = None
    feeder: Feeder | None = None
    safe_state: SafeState = field(default_factory=SafeState)
    config: Mapping[str, Any] = field(default_factory=dict)
    truth: TruthSource | None = field(default=None, repr=False)
    closers: list[Callable[[], None]] = field(default_factory=list, repr=False)

    def for_behaviours(self) -> Cell:
        """The same cell without ground truth: what behaviours may see."""
        return replace(self, truth=None)

    def connect(self) -> None:
        self.hand.connect()
        self.arm.connect()
        self.camera.start()

    def act(self) -> None:
        """Send the latest commands (the act step of the control cycle)."""
        self.hand.flush()

    def safe_current_ma(self, max_current_ma: float | None = None) -> float:
        """The current the safe state holds: the cell's, or the recipe's limit when that is lower."""
        if max_current_ma is None:
            return self.safe_state.current_ma
        return min(self.safe_state.current_ma, max_current_ma)

    def make_safe(self, max_current_ma: float | None = None) -> list[str]:
        """Stop the arm and put the hand in the safe state, at the lower of the cell's safe current
        and `max_current_ma` (the recipe's limit); returns what could not be done. A run calls it
        on the guarded view of the cell, so the hand's steps are clamped to the limits too.

        Every step is attempted even when an earlier one fails: a dead arm link must not leave the
        hand squeezing.
        """
        current = self.safe_current_ma(max_current_ma)
        problems: list[str] = []
        steps: list[tuple[str, Callable[[], None]]] = [
            ("stop the arm", self.arm.stop),
            (f"limit hand current to {current:g} mA", lambda: self.hand.set_current_limit_ma(current)),
            (f"{self.safe_state.hand} the hand", lambda: getattr(self.hand, self.safe_state.hand)()),
            ("send the hand command", self.hand.flush),
        ]
        for what, step in steps:
            try:
                step()
            except Exception as e:  # noqa: BLE001 - safety path: try every step
                log.error("safe state: could not %s: %s", what, e)
                problems.append(f"could not {what}: {e}")
        return problems

    def close(self) -> None:
        for what, step in (("camera", self.camera.stop), ("hand", self.hand.close),
                           ("arm", self.arm.close), *(("extra", c) for c in self.closers)):
            try:
                step()
            except Exception as e:  # noqa: BLE001 - closing: try every device
                log.warning("closing %s: %s", what, e)


def resolve_cell_path(name_or_path: str | Path) -> Path:
    """'sim' -> drivers/cells/sim.yaml; a path is used as given."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return p
    builtin = CELLS_DIR / f"{name_or_path}.yaml"
    if builtin.exists():
        return builtin
    names = sorted(x.stem for x in CELLS_DIR.glob("*.yaml"))
    raise CellConfigError.at(str(name_or_path),
                             f"no such cell config{did_you_mean(str(name_or_path), names)}; "
                             f"built-in cells: {', '.join(names)}")


def load_cell_config(name_or_path: str | Path) -> yamlsafe.LocDict:
    """A cell config by name or path, with its `extends` chain merged (see `merge_configs`). `cell`
    names this file's cell (its own `cell:`, else the file's stem; never a base's) and `_path` the
    file, for messages and relative paths."""
    path = resolve_cell_path(name_or_path)
    layers = _extends_chain(path)
    data = layers[0]
    for top in layers[1:]:
        data = merge_configs(data, top)
    data.pop("extends", None)
    if "cell" not in layers[-1]:
        data["cell"] = path.stem
    data["_path"] = str(path)
    return data


def _read_config(path: Path, at: Location | None) -> yamlsafe.LocDict:
    try:
        data = yamlsafe.load_file(path)
    except FileProblem as e:
        if at is not None and [p.message for p in e.problems] == ["file not found"]:
            raise CellConfigError(Problem(at, f"extends: no such cell config {path}", key="extends")) from None
        raise CellConfigError(e.problems) from None
    if not isinstance(data, yamlsafe.LocDict):
        raise CellConfigError.at(str(path), "a cell config must be a mapping")
    return data


def _extends_chain(path: Path) -> list[yamlsafe.LocDict]:
    """The files of `path`'s `extends` chain, the base-most first; each `extends` is a path
    relative to the file that names it."""
    layers: list[yamlsafe.LocDict] = []
    seen: list[Path] = []  # as read, for the messages
    current, at = path, None
    while True:
        earlier = [p.resolve() for p in seen]
        if current.resolve() in earlier:
            names = [str(p) for p in [*seen[earlier.index(current.resolve()):], current]]
            raise CellConfigError(Problem(at or Location(str(current)), f"extends cycle: {' -> '.join(names)}",
                                          key="extends"))
        seen.append(current)
        data = _read_config(current, at)
        layers.append(data)
        if "extends" not in data:
            return layers[::-1]
        target, at = data["extends"], data.value_loc("extends")
        if not isinstance(target, str) or not target.strip():
            raise CellConfigError(Problem(at, f"extends must be the path of a cell config (text), got {target!r}",
                                          key="extends"))
        current = current.parent / target


def merge_configs(base: yamlsafe.LocDict, top: yamlsafe.LocDict) -> yamlsafe.LocDict:
    """`top` over `base`: mappings merge key by key, any other value replaces. Every value keeps the
    YAML position of the file that set it, so a later problem names that file."""
    return yamlsafe.located_overlay(base, top, deep=True)


def parse_safe_state(config: yamlsafe.LocDict) -> SafeState:
    raw = config.get("safe_state", {}) or {}
    file = config.get("_path", "<cell>")
    if not isinstance(raw, Mapping):
        raise CellConfigError(Problem(yamlsafe.loc_of(config, "safe_state"),
                                      "safe_state must be a mapping", key="safe_state"))
    problems = check_keys(raw, ("hand", "current_ma"), file, "safe_state.")
    hand = raw.get("hand", "hold")
    if hand not in SAFE_HAND_ACTIONS:
        problems.append(Problem(yamlsafe.loc_of(raw, "hand"),
                                f"safe_state.hand must be one of {', '.join(SAFE_HAND_ACTIONS)}, "
                                f"got '{hand}'", key="safe_state.hand"))
    current = raw.get("current_ma", 150.0)
    if not isinstance(current, (int, float)) or isinstance(current, bool) or current <= 0:
        problems.append(Problem(yamlsafe.loc_of(raw, "current_ma"),
                                f"safe_state.current_ma must be a positive number (mA), got {current!r}",
                                key="safe_state.current_ma"))
    if problems:
        raise CellConfigError(problems)
    return SafeState(hand=hand, current_ma=float(current))


def make_cell(config: str | Path | Mapping[str, Any]) -> Cell:
    """Build a cell from a config name ('sim', 'mock'), a YAML path, or a loaded mapping."""
    if not isinstance(config, Mapping):
        config = load_cell_config(config)
    kind = config.get("kind")
    file = str(config.get("_path", "<cell>"))
    if kind not in KINDS:
        loc = yamlsafe.loc_of(config, "kind") if "kind" in config else yamlsafe.loc_of(config)
        raise CellConfigError(Problem(
            loc if loc.file != "<memory>" else Location(file, loc.line, loc.column),
            f"'kind' must be one of {', '.join(KINDS)}, got {kind!r}"
            f"{did_you_mean(str(kind), KINDS) if kind else ''}", key="kind"))
    module_name, _, func = KINDS[kind].partition(":")
    factory = getattr(importlib.import_module(module_name), func)
    return factory(config)
