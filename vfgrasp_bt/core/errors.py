"""The two error families: problems the user fixes in a file, and conditions at run time.

`FileProblem` and `FileErrors` carry file/line/column/node path/key so every message can point at
the exact place; `DeviceError` and its kin are raised by drivers while a cell runs.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass


class VfgraspError(Exception):
    """Base of every error this package raises on purpose."""


_CONTROL = {c: f"\\x{c:02x}" for c in (*range(32), 127)} | {10: "\\n", 13: "\\r", 9: "\\t"}


def one_line(text: str) -> str:
    """`text` with control characters escaped, so a message stays on one line whatever it quotes."""
    return text.translate(_CONTROL)


@dataclass(frozen=True)
class Location:
    """A place in a user's file; line and column are 1-based, 0 when unknown."""

    file: str
    line: int = 0
    column: int = 0

    def __str__(self) -> str:
        if self.line:
            return f"{self.file}:{self.line}:{self.column or 1}"
        return self.file


@dataclass(frozen=True)
class Problem:
    """One mistake in a file: where it is, which node and key, and what is wrong."""

    location: Location
    message: str
    node_path: str = ""
    key: str = ""

    def __str__(self) -> str:
        where = f"{self.location} "
        node = f"{self.node_path}: " if self.node_path else ""
        return one_line(f"{where}{node}{self.message}")


MAX_SHOWN = 50
"""Problems one error lists; the rest are counted in a last line (a file of 100,000 mistakes
must not print 100,000 lines)."""


class FileProblem(VfgraspError):
    """A problem the user fixes in a file (recipe, cell config, object file)."""

    def __init__(self, problems: Sequence[Problem] | Problem, shown: int | None = MAX_SHOWN):
        if isinstance(problems, Problem):
            problems = [problems]
        ordered = sorted(problems, key=lambda p: (p.location.file, p.location.line, p.location.column))
        self.total = len(ordered)  # before the cap
        if shown is not None and len(ordered) > shown:
            rest = len(ordered) - shown
            ordered = [*ordered[:shown], Problem(ordered[shown].location, f"... and {rest} more problems from here "
                                                 f"on, not shown (fix the {shown} above first)")]
        self.problems: list[Problem] = ordered
        super().__init__("\n".join(str(p) for p in self.problems))

    def __reduce__(self) -> tuple:  # picklable across processes (e.g. a spawn pool's worker)
        return (type(self), (self.problems, None), {"total": self.total})

    @classmethod
    def at(cls, file: str, message: str, line: int = 0, column: int = 0, node_path: str = "",
           key: str = "") -> FileProblem:
        return cls(Problem(Location(file, line, column), message, node_path, key))


class RecipeError(FileProblem):
    """A recipe (tree YAML) is wrong."""


class CellConfigError(FileProblem):
    """A cell configuration file is wrong."""


class ObjectFileError(FileProblem):
    """A simulated-object catalogue file is wrong."""


class ParameterError(VfgraspError):
    """A behaviour parameter has a wrong type, unit or range (raised before locations are known)."""

    def __init__(self, key: str, message: str):
        self.key = key
        self.message = message
        super().__init__(f"{key}: {message}" if key else message)

    def __reduce__(self) -> tuple:
        return (type(self), (self.key, self.message))


class ArgumentError(ParameterError):
    """A command-line option has a wrong value; `key` names the option and the value given
    (`--seed -1`), so the message blames what the user typed."""


class DeviceError(VfgraspError):
    """A device misbehaved at run time (timeout, alert, lost connection)."""

    def __init__(self, device: str, message: str):
        self.device = device
        self.message = message
        super().__init__(f"{device}: {message}")

    def __reduce__(self) -> tuple:
        return (type(self), (self.device, self.message))


class DeviceTimeout(DeviceError):
    """A device did not answer in time."""


class DeviceFault(DeviceError):
    """A device reported an error condition (servo alert, robot error mode)."""


class ConnectionLost(DeviceError):
    """A connection to a device dropped."""


class DependencyNotInstalled(VfgraspError):
    """An optional SDK is missing; the message names what to install."""


class PerceptionError(VfgraspError):
    """Perception cannot give a meaningful answer (e.g. the object is coloured like the hand)."""


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """Return ' (did you mean 'x'?)' for the closest choice, or ''."""
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""
