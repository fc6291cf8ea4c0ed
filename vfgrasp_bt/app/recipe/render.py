"""Pictures of a recipe's tree: unicode for the terminal, Graphviz (dot / svg / png) with the
blackboard data flow (which node reads and writes which key), all through py_trees.display.

The tree is built in a private blackboard (the global one is saved and restored around it), so
the picture holds this recipe's keys only; the keys the runner's implicit sense / perceive
children provide are drawn as written by one client of that name.
"""

from __future__ import annotations

import dataclasses
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import py_trees
import pydot
from py_trees.blackboard import Blackboard
from py_trees.common import Access

from behaviours.registry import Registry, default_registry
from vfgrasp_bt.app.recipe.builder import build_tree
from vfgrasp_bt.app.recipe.paths import display
from vfgrasp_bt.app.recipe.spec import NodeSpec, Recipe
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import DependencyNotInstalled
from vfgrasp_bt.core.types import Pose

IMPLICIT_CLIENT = "sense + perceive (implicit)"
FORMATS = ("dot", "svg", "png", "xml")


@contextmanager
def private_blackboard() -> Iterator[None]:
    saved = (dict(Blackboard.storage), dict(Blackboard.metadata), dict(Blackboard.clients))
    Blackboard.storage.clear()
    Blackboard.metadata.clear()
    Blackboard.clients.clear()
    try:
        yield
    finally:
        for target, old in zip((Blackboard.storage, Blackboard.metadata, Blackboard.clients), saved,
                               strict=True):
            target.clear()
            target.update(old)  # type: ignore[attr-defined]


SYMBOLS = {"sequence": "{-}", "selector": "[o]", "parallel": "/_/"}


def _value_text(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, Pose):
        return "(" + ", ".join(f"{x:g}" for x in v.as_tuple()) + ")"
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        return "{" + ", ".join(f"{f.name}={_value_text(getattr(v, f.name))}" for f in dataclasses.fields(v)
                               if getattr(v, f.name) is not None) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value_text(x) for x in v) + "]"
    return str(v)


def _line(node: NodeSpec) -> str:
    label = node.label or node.tag
    symbol = SYMBOLS.get(node.tag, "-->" if node.kind == "behaviour" else "-^-")
    if node.kind == "behaviour" and node.label:
        label = f"{node.label} ({node.tag})"
    given = [k for k in node.params if k in node.origins and node.origins[k].location is not None]
    if node.kind == "composite" and "memory" in node.params:
        flags = ["memory"] if node.params["memory"] else []
        given = [k for k in given if k != "memory"]
    else:
        flags = []
    text = " ".join([*flags, *(f"{k}={_value_text(node.params[k])}" for k in given)])
    if len(text) > 90:
        text = text[:87] + "..."
    source = f"  <- {node.include}" if node.include else ""
    return f"{symbol} {label}{'  ' + text if text else ''}{source}"


def text_tree(recipe: Recipe) -> str:
    """The recipe as a tree for the terminal: each node's tag (or name), the parameters the
    recipe sets (defaults left out), memory flags and where included subtrees come from."""
    lines = [f"{recipe.name}  ({display(Path(recipe.path))})"]

    def walk(node: NodeSpec, prefix: str, last: bool) -> None:
        lines.append(f"{prefix}{'└── ' if last else '├── '}{_line(node)}")
        child_prefix = prefix + ("    " if last else "│   ")
        for i, c in enumerate(node.children):
            walk(c, child_prefix, i == len(node.children) - 1)

    walk(recipe.tree, "", True)
    return "\n".join(lines) + "\n"


def dot_graph(recipe: Recipe, registry: Registry | None = None, blackboard: bool = True) -> pydot.Dot:
    reg = registry if registry is not None else default_registry()
    with private_blackboard():
        root = build_tree(recipe, reg)
        if blackboard:
            read = {k for n in recipe.nodes() if n.kind == "behaviour" and reg.get(n.tag)
                    for k in (*reg.get(n.tag).reads, *reg.get(n.tag).optional_reads)}  # type: ignore[union-attr]
            implicit = sorted(k for k in read if k in K.SCHEMA and K.SCHEMA[k].implicit)
            if implicit:
                client = py_trees.blackboard.Client(name=IMPLICIT_CLIENT)
                for key in implicit:
                    client.register_key(key=key, access=Access.WRITE)
        graph = py_trees.display.dot_tree(root, with_blackboard_variables=blackboard)
    graph.set_name(f"recipe_{recipe.name}".replace("-", "_"))
    return graph


def dot_available() -> bool:
    return shutil.which("dot") is not None


def write(recipe: Recipe, out: Path, registry: Registry | None = None, blackboard: bool = True) -> Path:
    """Write `out` (.dot, .svg, .png or .xml for BehaviorTree.CPP v4 / Groot2)."""
    fmt = out.suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        raise ValueError(f"cannot render '{out.name}': use one of {', '.join('.' + f for f in FORMATS)}")
    if fmt == "xml":
        from vfgrasp_bt.app.recipe.btcpp import to_xml

        out.write_text(to_xml(recipe, registry), encoding="utf-8")
        return out
    if fmt != "dot" and not dot_available():
        raise DependencyNotInstalled(
            f"rendering .{fmt} needs Graphviz's 'dot' program, which is not installed: "
            "apt-get install -y graphviz (or write a .dot file)")
    graph = dot_graph(recipe, registry, blackboard)
    graph.write(str(out), format="raw" if fmt == "dot" else fmt)
    return out
