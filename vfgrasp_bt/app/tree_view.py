"""`vfgrasp run --tree`: the tree in the terminal with each node's status, drawn again when a
status changes. A post-tick handler on the run's `py_trees.trees.BehaviourTree`; colour only
when the stream is a terminal."""

from __future__ import annotations

import sys
from typing import TextIO

import py_trees
from py_trees.common import Status

SYMBOLS = {Status.SUCCESS: "✓", Status.FAILURE: "✕", Status.RUNNING: "*", Status.INVALID: "-"}
COLOURS = {Status.SUCCESS: "\x1b[32m", Status.FAILURE: "\x1b[31m", Status.RUNNING: "\x1b[33m", Status.INVALID: ""}
RESET, HOME_CLEAR = "\x1b[0m", "\x1b[H\x1b[J"


def render(root: py_trees.behaviour.Behaviour, colour: bool = False, feedback: bool = True) -> str:
    """py_trees' unicode tree (composites as [-], [o], /_/, decorators as -^-), each node's status
    symbol and, for running nodes, its feedback."""
    lines: list[str] = []

    def walk(node: py_trees.behaviour.Behaviour, prefix: str, last: bool, top: bool) -> None:
        if isinstance(node, py_trees.composites.Sequence):
            kind = "[-] "
        elif isinstance(node, py_trees.composites.Selector):
            kind = "[o] "
        elif isinstance(node, py_trees.composites.Parallel):
            kind = "/_/ "
        elif isinstance(node, py_trees.decorators.Decorator):
            kind = "-^- "
        else:
            kind = "--> "
        status = f"[{SYMBOLS[node.status]}]"
        if colour and COLOURS[node.status]:
            status = f"{COLOURS[node.status]}{status}{RESET}"
        said = node.feedback_message if feedback and node.status == Status.RUNNING else ""
        note = f" -- {said}" if said else ""
        branch = "" if top else ("└── " if last else "├── ")
        lines.append(f"{prefix}{branch}{kind}{node.name} {status}{note}")
        kids = list(node.children)
        child_prefix = prefix if top else prefix + ("    " if last else "│   ")
        for i, kid in enumerate(kids):
            walk(kid, child_prefix, i == len(kids) - 1, False)

    walk(root, "", True, True)
    return "\n".join(lines)


class TreeView:
    """Draws the tree after a tick when a node's status changed (the feedback shown is that tick's)."""

    def __init__(self, stream: TextIO | None = None):
        self.stream = stream
        self._last = ""

    def __call__(self, tree: py_trees.trees.BehaviourTree) -> None:
        out = self.stream or sys.stderr
        tty = bool(getattr(out, "isatty", lambda: False)())
        key = render(tree.root, feedback=False)
        if key == self._last:
            return
        self._last = key
        text = render(tree.root, colour=tty)
        try:
            out.write(f"{HOME_CLEAR}{text}\n" if tty else f"{text}\n\n")
            out.flush()
        except OSError:  # a closed pipe must not stop the cell
            pass
