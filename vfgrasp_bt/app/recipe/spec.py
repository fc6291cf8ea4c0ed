"""The validated recipe: `Recipe` and its tree of `NodeSpec`s, with where every value came from.

Everything here is plain data produced by the loader; nothing touches py_trees, so a recipe can be
inspected, explained, rendered and written to a run folder without building a tree.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from vfgrasp_bt.core.errors import Location
from vfgrasp_bt.core.limits import Limits
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.types import Pose


@dataclass(frozen=True)
class Origin:
    """Where an effective value was set: a file position (None for a declared default) and how."""

    location: Location | None
    note: str = ""  # "default", "via $squeeze_thresholds (cream_puff.yaml:20:23)", "with: (sausage.yaml:9:13)"

    def __str__(self) -> str:
        where = str(self.location) if self.location is not None else "default"
        return f"{where} {self.note}".strip() if self.note and self.note != "default" else where


@dataclass(frozen=True)
class Overridden:
    """A value an `extends` chain (or `with:`) replaced, kept for `vfgrasp explain`."""

    value: Any
    location: Location


@dataclass(frozen=True)
class NodeSpec:
    """One node of the tree: a behaviour, a composite or a decorator, with its resolved parameters."""

    tag: str
    kind: str  # "behaviour", "composite" or "decorator"
    path: str  # e.g. tree/sequence[1]/retry/squeeze
    location: Location
    params: Mapping[str, Any]
    origins: Mapping[str, Origin]
    children: tuple[NodeSpec, ...] = ()
    label: str = ""  # the user's `name:` when given
    include: str = ""  # for the root of an included subtree: the subtree file

    @property
    def name(self) -> str:
        """The py_trees name: the node path without the leading 'tree/'."""
        return self.path.removeprefix("tree/")

    def walk(self) -> Iterator[NodeSpec]:
        yield self
        for c in self.children:
            yield from c.walk()


@dataclass(frozen=True)
class Setting:
    """One effective value of a section (limits, perception, params, object) and its origin."""

    key: str  # e.g. limits.max_current_ma, params.squeeze.ifg1
    value: Any
    unit: str
    origin: Origin
    overridden: tuple[Overridden, ...] = ()


@dataclass(frozen=True)
class Recipe:
    name: str
    path: Path
    sha256: str
    description: str
    object: Mapping[str, Any]
    limits: Limits
    perception: PerceptionSettings
    params: Mapping[str, Any]
    tree: NodeSpec
    settings: tuple[Setting, ...] = ()
    files: tuple[Path, ...] = ()
    root: Path = field(default=Path("."))
    version: int = 1

    def nodes(self) -> Iterator[NodeSpec]:
        return self.tree.walk()

    def resolved(self) -> dict[str, Any]:
        """The fully resolved recipe as plain data: includes inlined, `$` references substituted,
        defaults filled; loading it again gives the same tree."""
        return {
            "recipe": self.name,
            "version": self.version,
            "description": self.description,
            "object": plain(dict(self.object)),
            "limits": plain(self.limits),
            "perception": plain(self.perception),
            "params": plain(dict(self.params)),
            "tree": node_to_plain(self.tree),
        }

    def resolved_yaml(self) -> str:
        """`resolved()` as YAML text with a header naming the sources and their hash (run folders)."""
        header = [f"# resolved from {self.path} (sha256 {self.sha256})"]
        header += [f"#   uses {f}" for f in self.files[1:]]
        body = yaml.safe_dump(self.resolved(), sort_keys=False, allow_unicode=True, width=100)
        return "\n".join(header) + "\n" + body


def plain(value: Any) -> Any:
    """Convert resolved values (Pose, dataclasses, tuples) back to plain YAML data."""
    if isinstance(value, Pose):
        return {"x_mm": value.x_mm, "y_mm": value.y_mm, "z_mm": value.z_mm, "r_deg": value.r_deg}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, str) and value.startswith("$"):
        return "$" + value  # a literal dollar is written '$$' in recipes
    return value


def node_to_plain(node: NodeSpec) -> dict[str, Any]:
    body: dict[str, Any] = {}
    if node.label:
        body["name"] = node.label
    body.update({k: plain(v) for k, v in node.params.items()})
    if node.tag == "parallel" and body.get("policy") == "success_on_one":
        body.pop("synchronise", None)  # its default is filled in, but the loader refuses it here
    if node.kind == "composite":
        body["children"] = [node_to_plain(c) for c in node.children]
    elif node.kind == "decorator":
        body["child"] = node_to_plain(node.children[0])
    return {node.tag: body}
