"""Static data-flow check: every key a behaviour reads is written upstream on every path.

The check walks the tree once, carrying the set of blackboard keys that are certainly written
when a node starts (`start`), and computes for each node the keys certainly written when it ends
with SUCCESS and when it ends with FAILURE (`None` when it cannot end that way).

- behaviour: its `reads` must be in `start`; SUCCESS adds its `writes`; FAILURE adds nothing
  (a failing behaviour may have stopped before writing).
- sequence: child i starts with what child i-1 left on SUCCESS (they all succeeded before it);
  SUCCESS = the last child's SUCCESS set; FAILURE = what every child leaves on FAILURE (any may
  be the one that failed). Memory does not change this: a reactive sequence re-ticks the earlier
  children in the same tick, and they must succeed again before the later ones run.
- selector: child i starts with what child i-1 left on FAILURE (it runs only after they all
  failed); SUCCESS = what every child leaves on SUCCESS (any may be the one that succeeded),
  so a key read after a selector must be written by every child of it; FAILURE = the last
  child's FAILURE set.
- parallel: every child starts with `start` (siblings run side by side, none can rely on
  another); success_on_all: SUCCESS = the union of the children's SUCCESS sets; success_on_one:
  the intersection (the others may still be running); FAILURE = `start`.
- decorators map their child's sets as declared in `controls.Control.flow` (an inverter swaps
  them, a timeout's FAILURE may interrupt the child, failure_is_success never fails...).

Keys marked `implicit` in the schema are always there (the sense / perceive children in front);
an implicit key with `requires` (the object observation needs the object's colour model) is only
there once each required key is written upstream. `optional_reads` are not checked.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from behaviours.registry import Registry
from vfgrasp_bt.app.recipe.controls import CONTROLS
from vfgrasp_bt.app.recipe.spec import NodeSpec
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import Problem

Keys = frozenset[str]


def _inter(sets: Iterable[Keys | None]) -> Keys | None:
    out: Keys | None = None
    for s in sets:
        if s is None:
            continue
        out = s if out is None else out & s
    return out


@dataclass(frozen=True)
class Ends:
    success: Keys | None
    failure: Keys | None


def available(key: str, written: Keys) -> bool:
    if key in written:
        return True
    spec = K.SCHEMA.get(key)
    return spec is not None and spec.implicit and all(r in written for r in spec.requires)


class _Checker:
    def __init__(self, registry: Registry):
        self.registry = registry
        self.problems: list[Problem] = []
        self.writers: dict[str, list[str]] = {}

    def collect_writers(self, node: NodeSpec) -> None:
        for n in node.walk():
            cls = self.registry.get(n.tag) if n.kind == "behaviour" else None
            for key in getattr(cls, "writes", ()):
                self.writers.setdefault(key, []).append(n.path)

    def _in_turn(self, kids: list[NodeSpec], start: Keys, onward: str) -> tuple[Keys | None, list[Keys | None]]:
        """Children ticked in turn, each from where the one before ended `onward` (a sequence goes on on
        success, a selector on failure): the keys where the last one ends so, and each child's other end.
        A child after one that never ends `onward` is unreachable."""
        cur: Keys | None = start
        others: list[Keys | None] = []
        for c in kids:
            if cur is None:
                break
            ends = self.visit(c, cur)
            others.append(ends.failure if onward == "success" else ends.success)
            cur = ends.success if onward == "success" else ends.failure
        return cur, others

    def visit(self, node: NodeSpec, start: Keys) -> Ends:
        if node.kind == "behaviour":
            return self._leaf(node, start)
        kids = node.children
        if not kids:
            return Ends(start, start)
        if node.tag == "sequence":
            cur, fails = self._in_turn(kids, start, onward="success")
            return Ends(cur, _inter(fails))
        if node.tag == "selector":
            cur, succs = self._in_turn(kids, start, onward="failure")
            return Ends(_inter(succs), cur)
        if node.tag == "parallel":
            ends_all = [self.visit(c, start) for c in kids]
            if node.params.get("policy") == "success_on_one":
                success = _inter(e.success for e in ends_all)
            elif any(e.success is None for e in ends_all):
                success = None
            else:
                success = frozenset().union(*(e.success for e in ends_all if e.success is not None))
            return Ends(success, start)
        control = CONTROLS[node.tag]
        child = self.visit(kids[0], start)
        pick = {"succ": child.success, "fail": child.failure, "start": start, "never": None,
                "both": _inter([child.success, child.failure])}
        return Ends(pick[control.flow[0]], pick[control.flow[1]])

    def _leaf(self, node: NodeSpec, start: Keys) -> Ends:
        cls = self.registry.get(node.tag)
        if cls is None:
            return Ends(start, start)
        for key in cls.reads:
            if available(key, start):
                continue
            spec = K.SCHEMA.get(key)
            if spec is not None and spec.implicit:
                missing = [r for r in spec.requires if r not in start]
                msg = (f"reads {key}, which perception only provides once {', '.join(missing)} is "
                       f"written upstream{self._where(missing[0], node)}")
            else:
                msg = f"reads {key}, which is not written upstream on every path{self._where(key, node)}"
            self.problems.append(Problem(node.location, msg, node.path, key))
        return Ends(start | frozenset(cls.writes), start)

    def _where(self, key: str, node: NodeSpec) -> str:
        writers = [w for w in self.writers.get(key, []) if w != node.path]
        if not writers:
            return " (no node in the tree writes it)"
        shown = ", ".join(writers[:3]) + (" ..." if len(writers) > 3 else "")
        return f" (written by {shown}, not before this node on every path)"


def check_data_flow(tree: NodeSpec, registry: Registry, start: Iterable[str] = ()) -> list[Problem]:
    """Problems for every read that is not certainly written before it (see the module doc)."""
    checker = _Checker(registry)
    checker.collect_writers(tree)
    checker.visit(tree, frozenset(start))
    return checker.problems
