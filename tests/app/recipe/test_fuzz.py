"""A mutation fuzzer over the shipped recipes through the loader: byte flips, deletions, duplicated
lines, renamed keys, values swapped between nodes, type changes, aliases, deep nesting and unicode.
Every case is refused with a location (a FileProblem whose problems each name a file and, where
that file has text, a line; one line each) or accepted and buildable (`build_tree`); never another
exception, never longer than the per-case deadline.

Seeded and bounded in the suite (200 cases); a longer run:
    VFGRASP_FUZZ_CASES=5000 .venv/bin/python -m pytest tests/app/recipe/test_fuzz.py
"""

from __future__ import annotations

import os
import re
import shutil
from collections.abc import Callable
from datetime import timedelta
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from behaviours.registry import default_registry
from vfgrasp_bt.app.recipe.builder import build_tree
from vfgrasp_bt.app.recipe.loader import load_recipe, validate_file
from vfgrasp_bt.app.recipe.paths import trees_root
from vfgrasp_bt.core.errors import FileProblem

CASES = int(os.environ.get("VFGRASP_FUZZ_CASES", "200"))
DEADLINE_S = 5.0

SOURCE = trees_root()
FILES = sorted(p.relative_to(SOURCE).as_posix() for p in SOURCE.rglob("*.yaml"))

KEY = re.compile(rb"(?m)^([ \t]*(?:- +)?)([A-Za-z_$<][A-Za-z0-9_.$<-]*)([ \t]*):")
VALUE = re.compile(rb"(?m)(?<=: )([^\s{}\[\],#&*!|>'\"][^#\n{}\[\],]*?)(?=[ \t]*(?:[,}\]#\n]|$))")

VALUES = [
    b"0", b"-1", b"2.5", b"1e999", b"-1e999", b".nan", b".inf", b"9" * 400, b"-" + b"9" * 30, b"0x1F", b"0o17",
    b"1_000", b"true", b"no", b"null", b"~", b"''", b'""', b"'$x'", b"$squeeze_thresholds", b"$grasp_pose.x_mm",
    b"$nope", b"$$x", b"[]", b"{}", b"[1, 2, 3]", b"{a: 1}", b"{x_mm: 1, y_mm: 2, z_mm: 3}", b"12 cm", b"500 ms",
    b"nan mm", b"3 parsecs", b"-0", b"2001-01-01", b"2001-01-01 10:00:00", b"!!int 1.5", b"!!float abc",
    b"!!bool hello", b"!!map abc", b"!!map [a, b]", b"!!seq abc", b"!!str [1]", b"!!binary abc",
    b"!!timestamp x", b"!!set {a, b}", b"!!omap [a: 1, b: 2]", b"!!pairs [a: 1]", b"!!null x",
    b"!!python/object/apply:os.system [x]", b"!custom x", b"*undefined", b"&a 1", b"<<", b"? x", b"|\n  text",
    b'"\\x00"', b'"\\ud800"', b'"a\\nb"', b'"\\u202e"', b"\xef\xbb\xbf", b"include", b"subtrees/grasp.yaml",
    b"../outside.yaml", b"/etc/passwd", b"a" * 300 + b".yaml", b'"a\\0b.yaml"', b"sequence", b"{sequence: {}}",
    b"{wait: {}}", b"{include: subtrees/prepare.yaml}", b"[{wait: {}}]",
]
UNICODE = st.text(st.characters(codec="utf-8", categories=["L", "M", "N", "P", "S", "Zs"]), min_size=1,
                  max_size=6) | st.sampled_from(["\x00", "\t", "\r", "\u2028", "\ufeff", "\u202e", "\u0301",
                                                  "\U0001f600", "\x85", "\x7f", "'", '"', ":", "#", "- "])


def _pick(data: st.DataObject, matches: list[re.Match[bytes]]) -> re.Match[bytes] | None:
    return data.draw(st.sampled_from(matches)) if matches else None


def flip_byte(text: bytes, data: st.DataObject) -> bytes:
    i = data.draw(st.integers(0, max(0, len(text) - 1)))
    return text[:i] + bytes([data.draw(st.integers(0, 255))]) + text[i + 1:]


def delete(text: bytes, data: st.DataObject) -> bytes:
    i = data.draw(st.integers(0, len(text)))
    return text[:i] + text[i + data.draw(st.integers(1, 60)):]


def duplicate_line(text: bytes, data: st.DataObject) -> bytes:
    lines = text.splitlines(keepends=True) or [b""]
    i = data.draw(st.integers(0, len(lines) - 1))
    j = data.draw(st.integers(0, len(lines)))
    return b"".join([*lines[:j], lines[i], *lines[j:]])


def rename_key(text: bytes, data: st.DataObject) -> bytes:
    m = _pick(data, list(KEY.finditer(text)))
    if m is None:
        return text
    name = m.group(2)
    others = sorted({k.group(2) for k in KEY.finditer(text)})
    new = data.draw(st.sampled_from([name[:-1], name + b"x", name[1:] + name[:1], name.upper(), b"<<", b"tree",
                                     b"include", b"with", b"children", b"child", b"name", b"params", b"extends",
                                     b"memory", b"$x", b"?", *others]))
    return text[:m.start(2)] + new + text[m.end(2):]


def swap_values(text: bytes, data: st.DataObject) -> bytes:
    values = list(VALUE.finditer(text))
    a, b = _pick(data, values), _pick(data, values)
    if a is None or b is None or a.start() == b.start():
        return text
    first, second = sorted((a, b), key=lambda m: m.start())
    return (text[:first.start()] + second.group(1) + text[first.end():second.start()] + first.group(1)
            + text[second.end():])


def change_type(text: bytes, data: st.DataObject) -> bytes:
    m = _pick(data, list(VALUE.finditer(text)))
    new = data.draw(st.sampled_from(VALUES))
    if m is None:
        return text + b"\nx: " + new + b"\n"
    return text[:m.start(1)] + new + text[m.end(1):]


def insert_alias(text: bytes, data: st.DataObject) -> bytes:
    values = list(VALUE.finditer(text))
    a, b = _pick(data, values), _pick(data, values)
    if a is None or b is None or a.start() == b.start():
        return text + b"\nbomb: &b [" + b", ".join([b"lol"] * 9) + b"]\nmore: [" + b", ".join([b"*b"] * 9) + b"]\n"
    anchored, aliased = sorted((a, b), key=lambda m: m.start(), reverse=data.draw(st.booleans()))
    ref = data.draw(st.sampled_from([b"*fz", b"{<<: *fz}", b"[*fz, *fz, *fz]"]))
    edits = sorted([(anchored.start(1), anchored.start(1), b"&fz "), (aliased.start(1), aliased.end(1), ref)],
                   reverse=True)
    for start, end, new in edits:
        text = text[:start] + new + text[end:]
    return text


def deep_nest(text: bytes, data: st.DataObject) -> bytes:
    m = _pick(data, list(VALUE.finditer(text)))
    n = data.draw(st.integers(1, 300))
    opening, closing = data.draw(st.sampled_from([(b"[", b"]"), (b"{a: ", b"}")]))
    if m is None:
        return text + b"\nx: " + opening * n + b"1" + closing * n + b"\n"
    return text[:m.start(1)] + opening * n + m.group(1) + closing * n + text[m.end(1):]


def insert_unicode(text: bytes, data: st.DataObject) -> bytes:
    i = data.draw(st.integers(0, len(text)))
    return text[:i] + data.draw(UNICODE).encode("utf-8", "surrogatepass") + text[i:]


def shift_indent(text: bytes, data: st.DataObject) -> bytes:
    lines = text.splitlines(keepends=True) or [b""]
    i = data.draw(st.integers(0, len(lines) - 1))
    line = lines[i]
    lines[i] = b"  " + line if data.draw(st.booleans()) else line[2:] if line.startswith(b"  ") else b" " + line
    return b"".join(lines)


MUTATIONS: list[Callable[[bytes, st.DataObject], bytes]] = [
    flip_byte, delete, duplicate_line, rename_key, swap_values, change_type, insert_alias, deep_nest,
    insert_unicode, shift_indent]
# drawn more often: the mutations that keep the YAML readable reach the checks behind the parser
DRAWN = [*MUTATIONS, rename_key, swap_values, swap_values, change_type, change_type, change_type, insert_alias,
         duplicate_line]


@pytest.fixture(scope="module")
def corpus(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str]]:
    """A copy of the shipped trees (mutated one file at a time) and, for each file that is not a
    recipe of its own, a recipe that reads it (so a mutated subtree or base is loaded in use)."""
    root = tmp_path_factory.mktemp("fuzz") / "trees"
    shutil.copytree(SOURCE, root)
    users: dict[str, str] = {}
    for rel in FILES:
        v = validate_file(root / rel)
        if v.recipe is None:
            continue
        for f in v.recipe.files[1:]:
            users.setdefault(Path(f).relative_to(root.resolve()).as_posix(), rel)
    return root, users


def assert_located(e: FileProblem) -> None:
    """Every problem names a file and, where that file has text, a line; each on one line."""
    assert e.problems, "a refusal with no problem in it"
    for p in e.problems:
        text = str(p)
        assert p.location.file and "\n" not in text, text
        path = Path(p.location.file)
        if not p.location.line and path.is_file():
            assert not path.read_bytes().strip(), f"no line for a problem in a file with text: {text}"


def check(path: Path, follow: Path | None) -> None:
    """Refused with a location, or accepted and buildable: `path` itself, then a recipe reading it."""
    registry = default_registry()
    try:
        v = validate_file(path, registry=registry)
        if v.recipe is not None:
            build_tree(v.recipe, registry)
        if follow is not None:
            build_tree(load_recipe(follow, registry=registry), registry)
    except FileProblem as e:
        assert_located(e)


@settings(max_examples=CASES, derandomize=True, deadline=timedelta(seconds=DEADLINE_S), database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_mutated_recipes_are_refused_with_a_location_or_build(corpus, data):
    root, users = corpus
    rel = data.draw(st.sampled_from(FILES), label="file")
    path = root / rel
    original = path.read_bytes()
    text = original
    for mutate in data.draw(st.lists(st.sampled_from(DRAWN), min_size=1, max_size=3), label="mutations"):
        text = mutate(text, data)
    path.write_bytes(text)
    try:
        check(path, root / users[rel] if rel in users else None)
    finally:
        path.write_bytes(original)


def test_the_corpus_is_every_shipped_recipe_and_each_mutation_changes_something():
    assert len(FILES) >= 15 and "sausage.yaml" in FILES and "subtrees/grasp.yaml" in FILES
    text = (SOURCE / "sausage.yaml").read_bytes()
    changed: dict[str, int] = dict.fromkeys((m.__name__ for m in MUTATIONS), 0)

    @settings(max_examples=30, derandomize=True, database=None)
    @given(data=st.data())
    def mutate_each(data: st.DataObject) -> None:
        for mutate in MUTATIONS:
            changed[mutate.__name__] += mutate(text, data) != text

    mutate_each()
    assert all(changed.values()), changed
