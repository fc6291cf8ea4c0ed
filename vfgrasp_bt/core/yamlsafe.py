"""Safe YAML loading with source positions, for recipes, cell configs and object files.

Mappings and lists come back as `LocDict` / `LocList`, which remember the file, line and column
of every key and value so that later checks can point at the exact place. No Python object tags
(safe loader), a bounded number of aliases (billion laughs), a bounded file size, no duplicate
keys.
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


def _mark(file: str, node: yaml.Node) -> Location:
    return Location(file, node.start_mark.line + 1, node.start_mark.column + 1)


class _Loader(yaml.SafeLoader):
    def __init__(self, stream: str, file: str, max_aliases: int):
        super().__init__(stream)
        self.file = file
        self.max_aliases = max_aliases
        self.aliases = 0

    def compose_node(self, parent: Any, index: Any) -> Any:  # type: ignore[override]
        if self.check_event(yaml.AliasEvent):
            self.aliases += 1
            if self.aliases > self.max_aliases:
                ev = self.peek_event()
                raise FileProblem.at(
                    self.file, f"more than {self.max_aliases} YAML aliases: refused "
                    "(alias expansion can exhaust memory)", ev.start_mark.line + 1,
                    ev.start_mark.column + 1)
        return super().compose_node(parent, index)


def _construct_map(loader: _Loader, node: yaml.MappingNode) -> LocDict:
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
        out[key] = loader.construct_object(value_node, deep=True)
        out.key_locs[key] = _mark(loader.file, key_node)
        out.value_locs[key] = _mark(loader.file, value_node)
    return out


def _construct_seq(loader: _Loader, node: yaml.SequenceNode) -> LocList:
    out = LocList([loader.construct_object(n, deep=True) for n in node.value])
    out.loc = _mark(loader.file, node)
    out.item_locs = [_mark(loader.file, n) for n in node.value]
    return out


_Loader.add_constructor("tag:yaml.org,2002:map", _construct_map)
_Loader.add_constructor("tag:yaml.org,2002:seq", _construct_seq)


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
    except yaml.constructor.ConstructorError as e:
        mark = e.problem_mark or e.context_mark
        tag = (e.problem or "").replace("could not determine a constructor for the tag", "tag")
        raise FileProblem(Problem(
            Location(file, mark.line + 1 if mark else 0, mark.column + 1 if mark else 0),
            f"YAML tag not allowed: {tag.strip()} (only plain data is accepted)")) from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        what = " ".join(x for x in (e.context, e.problem) if x)
        raise FileProblem(Problem(
            Location(file, mark.line + 1 if mark else 0, mark.column + 1 if mark else 0),
            f"YAML syntax error: {what}")) from None
    except yaml.YAMLError as e:
        raise FileProblem.at(file, f"YAML error: {' '.join(str(e).split())}") from None
    except RecursionError:
        raise FileProblem.at(file, "YAML nesting too deep") from None
    finally:
        if loader is not None:
            loader.dispose()


def _line_col(text: str, position: int) -> tuple[int, int]:
    """1-based line and column of a character offset."""
    before = text[:position]
    return before.count("\n") + 1, position - (before.rfind("\n") + 1) + 1


def load_file(path: str | os.PathLike[str], max_bytes: int = MAX_BYTES,
              max_aliases: int = MAX_ALIASES, display: str | None = None) -> Any:
    """Load a YAML file safely; `display` is the name used in messages (default: the path)."""
    p = Path(path)
    name = display or str(path)
    try:
        size = p.stat().st_size
    except FileNotFoundError:
        raise FileProblem.at(name, "file not found") from None
    except OSError as e:
        raise FileProblem.at(name, f"cannot read: {e.strerror}") from None
    if not p.is_file():
        raise FileProblem.at(name, "not a regular file")
    if size > max_bytes:
        raise FileProblem.at(name, f"file is {size / 1e6:.1f} MB, over the {max_bytes / 1e6:.1f} MB "
                                   "limit for YAML files")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise FileProblem.at(name, "not UTF-8 text") from None
    except OSError as e:
        raise FileProblem.at(name, f"cannot read: {e.strerror}") from None
    return load_text(text, name, max_aliases)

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
