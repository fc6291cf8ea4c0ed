"""Pictures of a recipe's tree: unicode for the terminal, Graphviz (dot / svg / png) with the
blackboard data flow (which node reads and writes which key), all through py_trees.display.

The tree is built in a private blackboard (the global one is saved and restored around it), so
the picture holds this recipe's keys only; the keys the runner's implicit sense / perceive
children provide are drawn as written by one client of that name. Nodes are labelled with their
short names (`short_names`, shared with the BehaviorTree.CPP export) and plain-text flags: the
default Graphviz fonts have no glyph for py_trees' circled-M memory mark.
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


def short_names(root: NodeSpec) -> dict[str, str]:
    """A short name per node path, unique in the tree: the recipe's `name:` label, else the
    subtree name at the root of an included subtree, else the tag; a repeated name gets `_2`,
    `_3`, ... in tree order."""
    out: dict[str, str] = {}
    taken: set[str] = set()
    for node in root.walk():
        segments = node.path.split("/")
        base = node.label or (segments[-2] if node.include and len(segments) > 1 else node.tag)
        name, n = base, 1
        while name in taken:
            n += 1
            name = f"{base}_{n}"
        taken.add(name)
        out[node.path] = name
    return out


def _flags(node: NodeSpec) -> str:
    """The second line of a node's picture label: how the control node behaves, or the stage's tag
    when its name does not say it."""
    p = node.params
    if node.tag in ("sequence", "selector"):
        return "memory" if p["memory"] else "reactive"
    if node.tag == "parallel":
        return p["policy"].replace("_", " ")
    if node.tag == "retry":
        return f"{p['attempts']} attempts"
    if node.tag == "timeout":
        return f"{p['duration_s']:g} s"
    if node.tag == "repeat":
        return f"{p['count']} times"
    return ""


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


def dot_graph(recipe: Recipe, registry: Registry | None = None, blackboard: bool = True,
              implicit: bool = False) -> pydot.Dot:
    """The tree with its data flow: each stage's reads (green) and writes (blue). A key is laid out
    under the stages that write it, the tree keeps its shape. `implicit`: also the keys the runner's
    sense / perceive children provide every tick (frame, states, observations), which most stages
    read; left out they do not bury the keys stages pass to each other."""
    reg = registry if registry is not None else default_registry()
    with private_blackboard():
        root = build_tree(recipe, reg)
        if blackboard:
            read = {k for n in recipe.nodes() if n.kind == "behaviour" and reg.get(n.tag)
                    for k in (*reg.get(n.tag).reads, *reg.get(n.tag).optional_reads)}  # type: ignore[union-attr]
            provided = sorted(k for k in read if k in K.SCHEMA and K.SCHEMA[k].implicit)
            if implicit and provided:
                client = py_trees.blackboard.Client(name=IMPLICIT_CLIENT)
                for key in provided:
                    client.register_key(key=key, access=Access.WRITE)
            elif not implicit:
                for key in provided:
                    Blackboard.metadata.pop(key, None)
        graph = py_trees.display.dot_tree(root, with_blackboard_variables=blackboard)
    graph.set_name(f"recipe_{recipe.name}".replace("-", "_"))
    _relabel(graph, recipe.tree)
    if blackboard:
        _lay_out_keys(graph)
    return graph


def _lay_out_keys(graph: pydot.Dot) -> None:
    """Let the write edges rank each key below its writers (py_trees puts every key on one bottom
    row, where the edges to 20 keys cross into a tangle); read edges stay out of the ranking so the
    tree keeps its order."""
    for sub in graph.get_subgraphs():
        if sub.get_name().strip('"') == "Blackboard":
            sub.obj_dict["attributes"].pop("rank", None)
    for edge in graph.get_edges():
        if edge.get("color") == "blue":  # py_trees draws a write edge blue, a read edge green
            edge.obj_dict["attributes"].pop("constraint", None)
            edge.obj_dict["attributes"].pop("weight", None)


def _relabel(graph: pydot.Dot, tree: NodeSpec) -> None:
    """Short names and text flags on the tree's nodes; bare key paths on the blackboard's."""
    names = short_names(tree)
    labels: dict[str, str] = {}
    for node in tree.walk():
        short, flag = names[node.path], _flags(node)
        if not flag and node.kind == "behaviour" and not short.startswith(node.tag):
            flag = f"({node.tag})"
        labels[node.name] = f"{short}\n{flag}" if flag else short
    for item in [graph, *graph.get_subgraphs()]:
        for dot_node in item.get_nodes():
            name = dot_node.get_name().strip('"')
            if name in labels:
                dot_node.set("label", labels[name])
            elif name.startswith("/") and name in K.SCHEMA:
                dot_node.set("label", name)


def dot_available() -> bool:
    return shutil.which("dot") is not None


def write(recipe: Recipe, out: Path, registry: Registry | None = None, blackboard: bool = True,
          implicit: bool = False) -> Path:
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
    graph = dot_graph(recipe, registry, blackboard, implicit)
    graph.write(str(out), format="raw" if fmt == "dot" else fmt)
    return out
