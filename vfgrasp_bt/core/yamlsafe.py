"""Safe YAML loading with source positions, for recipes, cell configs and object files.

Mappings and lists come back as `LocDict` / `LocList`, which remember the file, line and column
of every key and value so that later checks can point at the exact place. No Python object tags
(safe loader), no duplicate keys, a bounded file size, and bounds checked while the document is
composed, before anything is built: the number of aliases, the nesting depth and the size the
document would have with every alias expanded (nodes and characters of text), so an alias bomb
is refused from its size, not by running out of memory. A tag that does not fit its value
(`!!int 1.5`, `!!map abc`) is refused at the value.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from vfgrasp_bt.core.errors import FileProblem, Location, Problem, did_you_mean

MAX_BYTES = 1_000_000
MAX_ALIASES = 64
MAX_DEPTH = 100
"""Nesting levels of mappings and lists (the shipped recipes use under 20)."""
MAX_NODES = 250_000
"""Nodes of the document with every alias expanded."""
MAX_TEXT = 2 * MAX_BYTES
"""Characters of scalar text of the document with every alias expanded."""

_TAG_PREFIX = "tag:yaml.org,2002:"


class LocDict(dict):
    """A mapping from YAML that knows where it and each of its keys and values came from."""

    loc: Location
    key_locs: dict[Any, Location]
    value_locs: dict[Any, Location]

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.loc = Location("<memory>")
        self.key_locs = {}
        self.value_locs = {}

    def key_loc(self, key: Any) -> Location:
        return self.key_locs.get(key, self.loc)

    def value_loc(self, key: Any) -> Location:
        return self.value_locs.get(key, self.key_loc(key))


class LocList(list):
    loc: Location
    item_locs: list[Location]

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        self.loc = Location("<memory>")
        self.item_locs = []

    def item_loc(self, i: int) -> Location:
        return self.item_locs[i] if i < len(self.item_locs) else self.loc


def loc_of(container: Any, key: Any = None) -> Location:
    """Best location for `container[key]` (or the container itself)."""
    if isinstance(container, LocDict):
        return container.loc if key is None else container.value_loc(key)
    if isinstance(container, LocList):
        return container.loc if key is None else container.item_loc(key)
    return Location("<memory>")


def located_copy(src: Mapping[str, Any], drop: tuple[str, ...] = ()) -> LocDict:
    """`src` without the keys `drop`, each value keeping the position it was read at."""
    out = LocDict()
    out.loc = loc_of(src)
    for k, v in src.items():
        if k in drop:
            continue
        out[k] = v
        if isinstance(src, LocDict):
            out.key_locs[k], out.value_locs[k] = src.key_loc(k), src.value_loc(k)
    return out


def located_overlay(base: Mapping[str, Any], top: Mapping[str, Any], deep: bool = False) -> LocDict:
    """`top`'s keys over `base`'s, each value keeping the position of the file that set it; `deep`:
    two mappings under one key merge key by key (else `top`'s replaces)."""
    out = located_copy(base)
    for k, v in top.items():
        if deep and isinstance(out.get(k), Mapping) and isinstance(v, Mapping):
            v = located_overlay(out[k], v, deep=True)
        out[k] = v
        if isinstance(top, LocDict):
            out.key_locs[k], out.value_locs[k] = top.key_loc(k), top.value_loc(k)
    if isinstance(top, LocDict):
        out.loc = top.loc
    return out


def _mark(file: str, node: yaml.Node) -> Location:
    return Location(file, node.start_mark.line + 1, node.start_mark.column + 1)


def _short(text: str, width: int = 60) -> str:
    """`text` cut to about `width` characters for a one-line message."""
    return text if len(text) <= width else f"{text[:width // 2]}...{text[-(width // 2 - 3):]}"


def _tag_name(tag: str) -> str:
    return f"!!{tag[len(_TAG_PREFIX):]}" if tag.startswith(_TAG_PREFIX) else tag


def _describe(node: yaml.Node) -> str:
    if isinstance(node, yaml.ScalarNode):
        return f"the value {_short(str(node.value), 40)!r}"
    return "a list" if isinstance(node, yaml.SequenceNode) else "a mapping"


class _Loader(yaml.SafeLoader):
    """The safe loader with positions, bounds checked while composing, and a key path for messages."""

    def __init__(self, stream: str, file: str, max_aliases: int):
        super().__init__(stream)
        self.file = file
        self.max_aliases = max_aliases
        self.aliases = 0
        # composing: the keys and indices down to the present node; per composed node its
        # expanded size (nodes, characters, levels); the running expanded size of the document
        self.path: list[str] = []
        self.level = 0  # of the present node: mappings and lists above it (a key is on its mapping's level)
        self.size: dict[int, tuple[int, int, int]] = {}
        self.nodes = 0
        self.text = 0
        self.explicit: set[int] = set()  # nodes whose tag was written, not resolved

    # composing -----------------------------------------------------------------------------------
    def _refuse(self, message: str, mark: Any) -> FileProblem:
        where = "".join(self.path).lstrip(".")
        return FileProblem.at(self.file, f"{_short(where) + ': ' if where else ''}{message}", mark.line + 1,
                              mark.column + 1, key=where)

    def _grow(self, nodes: int, text: int, mark: Any) -> None:
        self.nodes += nodes
        self.text += text
        if self.nodes > MAX_NODES:
            raise self._refuse(f"more than {MAX_NODES} YAML nodes with the aliases expanded: refused "
                               "(alias expansion can exhaust memory)", mark)
        if self.text > MAX_TEXT:
            raise self._refuse(f"more than {MAX_TEXT / 1e6:.1f} MB of text with the aliases expanded: "
                               "refused (alias expansion can exhaust memory)", mark)

    def compose_node(self, parent: Any, index: Any) -> Any:  # type: ignore[override]
        segment = (f"[{index}]" if isinstance(index, int) else
                   f".{_short(str(index.value), 40)}" if isinstance(index, yaml.ScalarNode) else "")
        key = parent is not None and index is None
        self.path.append(segment)
        self.level += not key
        try:
            return self._compose(parent, index)
        finally:
            self.path.pop()
            self.level -= not key

    def _compose(self, parent: Any, index: Any) -> Any:
        ev = self.peek_event()
        if isinstance(ev, yaml.AliasEvent):
            self.aliases += 1
            if self.aliases > self.max_aliases:
                raise FileProblem.at(self.file, f"more than {self.max_aliases} YAML aliases: refused "
                                     "(alias expansion can exhaust memory)", ev.start_mark.line + 1,
                                     ev.start_mark.column + 1)
            target = self.anchors.get(ev.anchor)
            if target is not None and id(target) not in self.size:
                raise self._refuse(f"alias *{ev.anchor} inside the node it refers to: refused "
                                   "(a recursive structure)", ev.start_mark)
            node = super().compose_node(parent, index)
            nodes, text, levels = self.size[id(node)]
            if self.level - 1 + levels > MAX_DEPTH:
                raise self._refuse(f"nesting deeper than {MAX_DEPTH} levels with alias *{ev.anchor} "
                                   "expanded: refused", ev.start_mark)
            self._grow(nodes, text, ev.start_mark)
            return node
        if self.level > MAX_DEPTH:
            raise self._refuse(f"nesting deeper than {MAX_DEPTH} levels: refused", ev.start_mark)
        explicit = getattr(ev, "tag", None) not in (None, "!")
        node = super().compose_node(parent, index)
        if explicit:
            self.explicit.add(id(node))
        if isinstance(node, yaml.ScalarNode):
            size = (1, len(node.value), 1)
        else:
            children = [n for pair in node.value for n in pair] if isinstance(node, yaml.MappingNode) \
                else node.value
            sizes = [self.size[id(c)] for c in children]
            size = (1 + sum(s[0] for s in sizes), sum(s[1] for s in sizes), 1 + max((s[2] for s in sizes), default=0))
        self.size[id(node)] = size
        self._grow(1, len(node.value) if isinstance(node, yaml.ScalarNode) else 0, ev.start_mark)
        return node

    # constructing --------------------------------------------------------------------------------
    def construct_object(self, node: Any, deep: bool = False) -> Any:  # type: ignore[override]
        if node.tag not in self.yaml_constructors:
            raise FileProblem.at(self.file, f"YAML tag not allowed: tag '{node.tag}' (only plain data is accepted)",
                                 node.start_mark.line + 1, node.start_mark.column + 1)
        try:
            return super().construct_object(node, deep=deep)
        except yaml.constructor.ConstructorError as e:
            if id(node) in self.explicit or e.problem_mark is None:
                raise self._misfit(node, e) from None
            raise FileProblem.at(self.file, f"YAML error: {' '.join(x for x in (e.context, e.problem) if x)}",
                                 e.problem_mark.line + 1, e.problem_mark.column + 1) from None
        except (ValueError, TypeError, KeyError, AttributeError, IndexError, OverflowError) as e:
            raise self._misfit(node, e) from None

    def _misfit(self, node: Any, e: Exception) -> FileProblem:
        """A value its tag cannot make: `!!int 1.5`, `!!map abc`, a 5000-digit integer."""
        where = "".join(self.path).lstrip(".")
        kind = _tag_name(node.tag)
        if id(node) in self.explicit:
            what = f"YAML tag {kind} does not fit {_describe(node)}"
        else:
            detail = f" ({_short(' '.join(str(e).split()), 50)})" if isinstance(e, ValueError) else ""
            what = f"cannot read {_describe(node)} as {kind.removeprefix('!!')}{detail}"
        return FileProblem.at(self.file, f"{_short(where) + ': ' if where else ''}{what}",
                              node.start_mark.line + 1, node.start_mark.column + 1, key=where)


def _construct_map(loader: _Loader, node: yaml.MappingNode) -> LocDict:
    if not isinstance(node, yaml.MappingNode):
        raise TypeError("not a mapping")
    explicit = sum(1 for k, _ in node.value if k.tag != "tag:yaml.org,2002:merge")
    loader.flatten_mapping(node)
    # flatten_mapping puts the pairs merged in by `<<:` first; explicit keys may override them.
    merged = len(node.value) - explicit
    out = LocDict()
    out.loc = _mark(loader.file, node)
    overridable: set[Any] = set()
    for i, (key_node, value_node) in enumerate(node.value):
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise FileProblem.at(loader.file, "a mapping key must be a plain value",
                                 key_node.start_mark.line + 1, key_node.start_mark.column + 1) from None
        if i < merged:
            overridable.add(key)
        elif key in overridable:
            overridable.discard(key)
        elif key in out:
            first = out.key_locs[key]
            raise FileProblem.at(loader.file, f"duplicate key '{key}' (first at line {first.line})",
                                 key_node.start_mark.line + 1, key_node.start_mark.column + 1,
                                 key=str(key))
        loader.path.append(f".{_short(str(key), 40)}")
        try:
            out[key] = loader.construct_object(value_node, deep=True)
        finally:
            loader.path.pop()
        out.key_locs[key] = _mark(loader.file, key_node)
        out.value_locs[key] = _mark(loader.file, value_node)
    return out


def _construct_seq(loader: _Loader, node: yaml.SequenceNode) -> LocList:
    if not isinstance(node, yaml.SequenceNode):
        raise TypeError("not a list")
    items = []
    for i, n in enumerate(node.value):
        loader.path.append(f"[{i}]")
        try:
            items.append(loader.construct_object(n, deep=True))
        finally:
            loader.path.pop()
    out = LocList(items)
    out.loc = _mark(loader.file, node)
    out.item_locs = [_mark(loader.file, n) for n in node.value]
    return out


_Loader.add_constructor("tag:yaml.org,2002:map", _construct_map)
_Loader.add_constructor("tag:yaml.org,2002:seq", _construct_seq)
# `<<` anywhere but as a mapping key (where flatten_mapping merges it) is just text
_Loader.add_constructor("tag:yaml.org,2002:merge", yaml.SafeLoader.construct_scalar)


def load_text(text: str, file: str = "<string>", max_aliases: int = MAX_ALIASES) -> Any:
    """Parse YAML text; raises FileProblem (one line, with position) on any syntax problem."""
    loader: _Loader | None = None
    try:
        loader = _Loader(text, file, max_aliases)  # the reader checks for unprintable characters here
        return loader.get_single_data()
    except FileProblem:
        raise
    except yaml.reader.ReaderError as e:
        line, column = _line_col(text, e.position)
        what = f"character #x{e.character:04x}" if isinstance(e.character, int) else "byte"
        raise FileProblem.at(file, f"YAML syntax error: unacceptable {what}: {e.reason}", line, column) from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        what = " ".join(x for x in (e.context, e.problem) if x)
        raise FileProblem(Problem(
            Location(file, mark.line + 1 if mark else 0, mark.column + 1 if mark else 0),
            f"YAML syntax error: {what}")) from None
    except yaml.YAMLError as e:
        raise FileProblem.at(file, f"YAML error: {' '.join(str(e).split())}") from None
    finally:
        if loader is not None:
            loader.dispose()


def _line_col(text: str, position: int) -> tuple[int, int]:
    """1-based line and column of a character offset."""
    before = text[:position]
    return before.count("\n") + 1, position - (before.rfind("\n") + 1) + 1


def decode(data: bytes, name: str) -> str:
    """UTF-8 text of a file's bytes; refused at the line and column (and byte offset) of the first
    byte that is not UTF-8."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        before = data[:e.start]
        line_start = before.rfind(b"\n") + 1
        column = len(before[line_start:].decode("utf-8", errors="replace")) + 1
        raise FileProblem.at(name, f"not UTF-8 text: byte 0x{data[e.start]:02x} at byte offset {e.start} "
                                   "(save the file as UTF-8)", before.count(b"\n") + 1, column) from None


def load_file(path: str | os.PathLike[str], max_bytes: int = MAX_BYTES,
              max_aliases: int = MAX_ALIASES, display: str | None = None) -> Any:
    """Load a YAML file safely; `display` is the name used in messages (default: the path)."""
    p = Path(path)
    name = display or str(path)
    try:
        size = p.stat().st_size
        regular = p.is_file()
    except FileNotFoundError:
        raise FileProblem.at(name, "file not found") from None
    except OSError as e:
        raise FileProblem.at(name, f"cannot read: {e.strerror}") from None
    except ValueError:  # a NUL byte in the path
        raise FileProblem.at(name, "cannot read: the path contains a NUL byte") from None
    if not regular:
        raise FileProblem.at(name, "not a regular file")
    if size > max_bytes:
        raise FileProblem.at(name, f"file is {size / 1e6:.1f} MB, over the {max_bytes / 1e6:.1f} MB "
                                   "limit for YAML files")
    try:
        data = p.read_bytes()
    except OSError as e:
        raise FileProblem.at(name, f"cannot read: {e.strerror}") from None
    return load_text(decode(data[:max_bytes + 1], name), name, max_aliases)

def check_keys(mapping: Mapping[str, Any], allowed: tuple[str, ...] | list[str], file: str,
               prefix: str = "") -> list[Problem]:
    """Problems for keys of a config mapping that are not `allowed`, with positions and near misses."""
    problems = []
    for k in mapping:
        if k in allowed or str(k).startswith("_"):
            continue
        loc = mapping.key_loc(k) if isinstance(mapping, LocDict) else Location(file)
        problems.append(Problem(loc, f"unknown key '{prefix}{k}'{did_you_mean(str(k), allowed)}",
                                key=f"{prefix}{k}"))
    return problems
