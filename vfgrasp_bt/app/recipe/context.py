"""The loader's working state: collected problems, files read (for the hash), the recipe roots.

Problems are collected, not raised, so that one `vfgrasp validate` lists every mistake at once.
Files are only read from inside the roots (in search order: `paths`), and the number of files, the
number of nodes and the depth of the tree (includes counted) are bounded so a hostile recipe cannot
make the loader work forever or recurse past Python's stack. A path that cannot name a file (a NUL
byte, a name over 255 bytes, a symlink loop) is a problem at the place that wrote it.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from behaviours.registry import Registry
from vfgrasp_bt.app.recipe.paths import display
from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import FileProblem, Location, Problem

MAX_FILES = 200
MAX_NODES = 5000
MAX_TREE_DEPTH = 64
"""Levels of nodes from the root to a leaf, an include counting as one (the shipped trees use under 15)."""
MAX_PATH_CHARS = 1024
MAX_NAME_BYTES = 255
"""The longest file or folder name most file systems take."""


class _Sentinel:
    def __init__(self, name: str):
        self.name = name

    def __repr__(self) -> str:
        return self.name


# a subtree parameter that only the including recipe gives (standalone subtree validation)
UNSET: Any = _Sentinel("UNSET")
# a value whose `$` reference failed (already reported): checks on it are skipped
BROKEN: Any = _Sentinel("BROKEN")


def shown(value: Any, width: int = 60) -> str:
    """`value` as Python writes it (text quoted, control characters escaped), cut to about `width`
    characters for a one-line message."""
    quoted = repr(value)
    return quoted if len(quoted) <= width else f"{quoted[:width // 2]}...{quoted[-(width // 2 - 3):]}"


def path_problem(text: str) -> str:
    """Why the text of an include / extends path cannot name a file ('' when it can)."""
    control = next((c for c in text if ord(c) < 32 or ord(c) == 127), None)
    if control is not None:
        return f"contains the control character {control!r}"
    if len(text) > MAX_PATH_CHARS:
        return f"is {len(text)} characters long (at most {MAX_PATH_CHARS})"
    size = max(len(part.encode("utf-8", "surrogatepass")) for part in text.replace("\\", "/").split("/"))
    if size > MAX_NAME_BYTES:
        return f"has a name of {size} bytes (a file or folder name has at most {MAX_NAME_BYTES})"
    return ""


def has_sentinel(value: Any) -> bool:
    if value is UNSET or value is BROKEN:
        return True
    if isinstance(value, dict):
        return any(has_sentinel(v) for v in value.values())
    if isinstance(value, list):
        return any(has_sentinel(v) for v in value)
    return False


@dataclass
class Context:
    registry: Registry
    roots: list[Path]  # in search order: the recipe's own root, the search path, the built-in trees
    problems: list[Problem] = field(default_factory=list)
    files: dict[Path, str] = field(default_factory=dict)  # path -> sha256, in the order read
    cache: dict[Path, Any] = field(default_factory=dict)
    include_stack: list[Path] = field(default_factory=list)
    nodes: int = 0
    depth: int = 0  # of the node being parsed
    check_flow: bool = True

    def add(self, loc: Location, message: str, node_path: str = "", key: str = "") -> None:
        self.problems.append(Problem(loc, message, node_path, key))

    def name(self, path: Path) -> str:
        return display(path)

    def resolve(self, text: Any, from_file: Path, loc: Location, what: str, node_path: str = "",
                key: str = "") -> Path | None:
        """Resolve an include/extends path: relative to the including file, else to each root in
        order; refused when absolute or outside every root (symlinks followed)."""
        if not isinstance(text, str) or not text.strip():
            self.add(loc, f"'{what}' must be a file path (text), got {text!r}", node_path, key)
            return None
        given = Path(text)
        roots = [r.resolve() for r in self.roots]
        if given.is_absolute():
            self.add(loc, f"{what} path '{text}' is absolute: give a path relative to the recipe "
                          f"(inside {_roots_text(roots)})", node_path, key)
            return None
        folders = list(dict.fromkeys([from_file.parent.resolve(), *roots]))
        looked: list[Path] = []
        for folder in folders:
            candidate = (folder / given).resolve()
            inside = any(candidate.is_relative_to(r) for r in roots)
            if candidate.is_file() and not inside:  # e.g. a symlink out of the roots: refused, not skipped
                looked = []
                break
            if inside:
                if candidate.is_file():
                    return candidate
                looked.append(folder)
        if not looked:
            self.add(loc, f"{what} path '{text}' is outside {_roots_text(roots)} "
                          f"(includes and extends must stay inside {'it' if len(roots) == 1 else 'them'})",
                     node_path, key)
            return None
        self.add(loc, f"{what} file '{text}' not found (looked in {_and(f'{display(d)}/' for d in looked)})",
                 node_path, key)
        return None

    def find(self, text: Any, from_file: Path, loc: Location, what: str, node_path: str = "",
             key: str = "") -> Path | None:
        """`resolve`, with a path text that cannot name a file, or a file system that cannot follow
        it (a symlink loop), reported at `loc` rather than raised."""
        if isinstance(text, str) and path_problem(text):
            self.add(loc, f"{what} path {shown(text)} {path_problem(text)}", node_path, key)
            return None
        try:
            return self.resolve(text, from_file, loc, what, node_path, key)
        except (OSError, RuntimeError, ValueError) as e:  # RuntimeError: Path.resolve's symlink loop
            reason = e.strerror if isinstance(e, OSError) and e.strerror else (
                "a symlink loop" if isinstance(e, RuntimeError) else str(e))
            self.add(loc, f"{what} path {shown(str(text))} cannot be followed: {reason}", node_path, key)
            return None

    def load(self, path: Path, loc: Location | None = None) -> Any:
        """Read a YAML file once (cached), recording its hash; problems are collected. A file with
        nothing in it (empty, only comments, or `null`) is a problem too: every file the loader
        reads must hold a mapping."""
        if path in self.cache:
            return self.cache[path]
        if len(self.files) >= MAX_FILES:
            self.add(loc or Location(self.name(path)),
                     f"more than {MAX_FILES} files pulled in: refused")
            return None
        name = self.name(path)
        try:
            data = yamlsafe.load_file(path, display=name)
            raw = path.read_bytes()
        except FileProblem as e:
            self.problems.extend(e.problems)
            data = None
        except OSError as e:  # the file went away between reading and hashing it
            self.add(Location(name), f"cannot read: {e.strerror}")
            data = None
        else:
            self.files[path] = hashlib.sha256(raw).hexdigest()
            if data is None:
                where = Location(name, 1, 1) if raw.strip() else Location(name)
                self.add(where, "the file is empty" + (" apart from comments" if raw.strip() else "")
                         + ": a recipe, base or subtree is a mapping of top-level keys")
        self.cache[path] = data
        return data

    def count_node(self, loc: Location) -> bool:
        """Count a node about to be parsed at `self.depth`; False (reported once) past the bounds."""
        self.nodes += 1
        if self.nodes == MAX_NODES + 1:
            self.add(loc, f"more than {MAX_NODES} tree nodes: refused")
        if self.depth > MAX_TREE_DEPTH:
            if not any(p.message.startswith("the tree is nested deeper") for p in self.problems):
                self.add(loc, f"the tree is nested deeper than {MAX_TREE_DEPTH} levels (includes counted): refused")
            return False
        return self.nodes <= MAX_NODES

    def sha256(self) -> str:
        """The recipe's hash: each file read, named relative to the first root holding it, and its content."""
        h = hashlib.sha256()
        roots = [r.resolve() for r in self.roots]
        for path, digest in self.files.items():
            root = next((r for r in roots if path.is_relative_to(r)), None)
            rel = path.relative_to(root) if root is not None else path
            h.update(f"{rel}\0{digest}\n".encode())
        return h.hexdigest()


def _and(items: Any) -> str:
    """'a', 'a and b', 'a, b and c'."""
    words = list(dict.fromkeys(items))
    return words[0] if len(words) == 1 else f"{', '.join(words[:-1])} and {words[-1]}"


def _roots_text(roots: list[Path]) -> str:
    folders = _and(f"{display(r)}/" for r in roots)
    return f"the recipe root {folders}" if len(roots) == 1 else f"the recipe roots {folders}"
