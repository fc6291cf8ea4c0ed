"""The loader's context: include/extends paths stay inside the recipe root, problems are
collected (not raised), files are read once and hashed, and the node count is bounded."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from vfgrasp_bt.app.recipe import context as context_module
from vfgrasp_bt.app.recipe.context import BROKEN, UNSET, Context, has_sentinel
from vfgrasp_bt.core.errors import Location

LOC = Location("trees/main.yaml", 3, 12)


@pytest.fixture
def tree(tmp_path: Path, monkeypatch) -> Path:
    """tmp/trees/{main.yaml, sub/part.yaml, common.yaml}, tmp/outside.yaml; cwd = tmp."""
    monkeypatch.chdir(tmp_path)
    root = tmp_path / "trees"
    (root / "sub").mkdir(parents=True)
    (root / "main.yaml").write_text("recipe: main\n")
    (root / "sub" / "part.yaml").write_text("subtree: part\n")
    (root / "common.yaml").write_text("subtree: common\n")
    (tmp_path / "outside.yaml").write_text("subtree: outside\n")
    return root


def test_relative_to_the_including_file_first(reg, tree):
    ctx = Context(reg, [tree])
    (tree / "sub" / "common.yaml").write_text("subtree: near\n")
    got = ctx.resolve("common.yaml", tree / "sub" / "part.yaml", LOC, "include")
    assert got == (tree / "sub" / "common.yaml").resolve()
    assert ctx.problems == []


def test_falls_back_to_the_root(reg, tree):
    ctx = Context(reg, [tree])
    got = ctx.resolve("common.yaml", tree / "sub" / "part.yaml", LOC, "include")
    assert got == (tree / "common.yaml").resolve()
    assert ctx.resolve("sub/part.yaml", tree / "sub" / "part.yaml", LOC, "include") == \
        (tree / "sub" / "part.yaml").resolve()


def test_absolute_path_is_refused(reg, tree):
    ctx = Context(reg, [tree])
    assert ctx.resolve(str(tree / "common.yaml"), tree / "main.yaml", LOC, "include", "tree/x", "include") is None
    (p,) = ctx.problems
    assert p.message == (f"include path '{tree / 'common.yaml'}' is absolute: give a path relative to the "
                         "recipe (inside the recipe root trees/)")
    assert (p.location, p.node_path, p.key) == (LOC, "tree/x", "include")


def test_path_outside_the_root_is_refused(reg, tree):
    ctx = Context(reg, [tree])
    assert ctx.resolve("../outside.yaml", tree / "main.yaml", LOC, "extends") is None
    assert ctx.problems[0].message == ("extends path '../outside.yaml' is outside the recipe root trees/ "
                                       "(includes and extends must stay inside it)")


def test_symlink_escaping_the_root_is_refused(reg, tree):
    os.symlink(tree.parent / "outside.yaml", tree / "link.yaml")
    ctx = Context(reg, [tree])
    assert ctx.resolve("link.yaml", tree / "main.yaml", LOC, "include") is None
    assert "is outside the recipe root trees/" in ctx.problems[0].message


def test_symlink_inside_the_root_is_followed(reg, tree):
    os.symlink(tree / "sub" / "part.yaml", tree / "alias.yaml")
    ctx = Context(reg, [tree])
    assert ctx.resolve("alias.yaml", tree / "main.yaml", LOC, "include") == (tree / "sub" / "part.yaml").resolve()


def test_not_found_names_both_folders_looked_in(reg, tree):
    ctx = Context(reg, [tree])
    assert ctx.resolve("nope.yaml", tree / "sub" / "part.yaml", LOC, "include") is None
    assert ctx.problems[0].message == "include file 'nope.yaml' not found (looked in trees/sub/ and trees/)"


def test_not_found_from_the_root_names_it_once(reg, tree):
    ctx = Context(reg, [tree])
    ctx.resolve("nope.yaml", tree / "main.yaml", LOC, "include")
    assert ctx.problems[0].message == "include file 'nope.yaml' not found (looked in trees/)"


@pytest.fixture
def lib(tmp_path: Path) -> Path:
    """A second root: tmp/lib/{common.yaml, only.yaml}."""
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "common.yaml").write_text("subtree: lib_common\n")
    (lib / "only.yaml").write_text("subtree: only\n")
    return lib


def test_roots_are_searched_in_order(reg, tree, lib):
    ctx = Context(reg, [tree, lib])
    assert ctx.resolve("common.yaml", tree / "main.yaml", LOC, "include") == (tree / "common.yaml").resolve()
    assert ctx.resolve("only.yaml", tree / "main.yaml", LOC, "include") == (lib / "only.yaml").resolve()
    ctx = Context(reg, [lib, tree])
    assert ctx.resolve("common.yaml", tree / "sub" / "part.yaml", LOC, "include") == (lib / "common.yaml").resolve()
    assert ctx.problems == []


def test_not_found_names_every_place_looked_in(reg, tree, lib):
    ctx = Context(reg, [tree, lib])
    assert ctx.resolve("nope.yaml", tree / "sub" / "part.yaml", LOC, "include") is None
    assert ctx.problems[0].message == "include file 'nope.yaml' not found (looked in trees/sub/, trees/ and lib/)"


def test_outside_every_root_names_them_all(reg, tree, lib):
    ctx = Context(reg, [tree, lib])
    assert ctx.resolve("../outside.yaml", tree / "main.yaml", LOC, "extends") is None
    assert ctx.resolve("/etc/passwd", tree / "main.yaml", LOC, "extends") is None
    assert [p.message for p in ctx.problems] == [
        "extends path '../outside.yaml' is outside the recipe roots trees/ and lib/ (includes and extends must "
        "stay inside them)",
        "extends path '/etc/passwd' is absolute: give a path relative to the recipe (inside the recipe roots "
        "trees/ and lib/)"]


def test_a_file_of_another_root_may_include_one_of_the_first(reg, tree, lib):
    ctx = Context(reg, [tree, lib])
    assert ctx.resolve("sub/part.yaml", lib / "only.yaml", LOC, "include") == (tree / "sub" / "part.yaml").resolve()


def test_a_folder_is_not_a_file(reg, tree):
    ctx = Context(reg, [tree])
    assert ctx.resolve("sub", tree / "main.yaml", LOC, "include") is None
    assert "include file 'sub' not found" in ctx.problems[0].message


@pytest.mark.parametrize("value", [None, "", "  ", 3, ["a.yaml"]])
def test_path_must_be_text(reg, tree, value):
    ctx = Context(reg, [tree])
    assert ctx.resolve(value, tree / "main.yaml", LOC, "include") is None
    assert ctx.problems[0].message == f"'include' must be a file path (text), got {value!r}"


def test_problems_are_collected_not_raised(reg, tree):
    ctx = Context(reg, [tree])
    ctx.resolve("/etc/passwd", tree / "main.yaml", LOC, "include")
    ctx.resolve("../outside.yaml", tree / "main.yaml", LOC, "include")
    ctx.add(LOC, "something else", "tree/a", "k")
    assert [p.message.split(" ")[0] for p in ctx.problems] == ["include", "include", "something"]
    assert (ctx.problems[2].node_path, ctx.problems[2].key) == ("tree/a", "k")


def test_load_reads_once_caches_and_hashes(reg, tree):
    ctx = Context(reg, [tree])
    path = (tree / "main.yaml").resolve()
    first = ctx.load(path)
    assert first == {"recipe": "main"}
    path.write_text("recipe: changed\n")
    assert ctx.load(path) is first
    assert list(ctx.files) == [path] and len(ctx.files[path]) == 64


def test_load_collects_yaml_problems(reg, tree):
    bad = tree / "bad.yaml"
    bad.write_text("a: [1, 2\n")
    ctx = Context(reg, [tree])
    assert ctx.load(bad) is None
    assert ctx.problems and ctx.problems[0].location.file == "trees/bad.yaml"
    assert bad not in ctx.files


def test_sha256_depends_on_content_and_relative_names(reg, tree):
    def digest() -> str:
        ctx = Context(reg, [tree])
        ctx.load((tree / "main.yaml").resolve())
        ctx.load((tree / "common.yaml").resolve())
        return ctx.sha256()

    a = digest()
    assert digest() == a
    (tree / "common.yaml").write_text("subtree: common2\n")
    assert digest() != a


def test_file_count_is_bounded(reg, tree, monkeypatch):
    monkeypatch.setattr(context_module, "MAX_FILES", 1)
    ctx = Context(reg, [tree])
    ctx.load((tree / "main.yaml").resolve())
    assert ctx.load((tree / "common.yaml").resolve(), LOC) is None
    assert ctx.problems[0].message == "more than 1 files pulled in: refused"
    assert ctx.problems[0].location == LOC


def test_node_count_is_bounded_and_reported_once(reg, tree, monkeypatch):
    monkeypatch.setattr(context_module, "MAX_NODES", 2)
    ctx = Context(reg, [tree])
    assert [ctx.count_node(LOC) for _ in range(4)] == [True, True, False, False]
    assert [p.message for p in ctx.problems] == ["more than 2 tree nodes: refused"]


def test_sentinels_are_found_anywhere_in_a_value():
    assert has_sentinel(UNSET) and has_sentinel(BROKEN)
    assert has_sentinel({"a": [1, {"b": BROKEN}]})
    assert not has_sentinel({"a": [1, {"b": None}]})
    assert repr(UNSET) == "UNSET" and repr(BROKEN) == "BROKEN"


@pytest.mark.parametrize(("text", "expected"), [
    ("sub/a\0b.yaml", "include path 'sub/a\\x00b.yaml' contains the control character '\\x00'"),
    ("sub/a\nb.yaml", "include path 'sub/a\\nb.yaml' contains the control character '\\n'"),
    ("x" * 300 + ".yaml", "include path 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxx...xxxxxxxxxxxxxxxxxxxxx.yaml' has a name of "
                          "305 bytes (a file or folder name has at most 255)"),
    ("a/" * 600 + "x.yaml", "include path 'a/a/a/a/a/a/a/a/a/a/a/a/a/a/a...a/a/a/a/a/a/a/a/a/a/x.yaml' is 1206 "
                            "characters long (at most 1024)"),
])
def test_a_path_text_that_cannot_name_a_file_is_refused_where_written(reg, tree, text, expected):
    ctx = Context(reg, [tree])
    assert ctx.find(text, tree / "main.yaml", LOC, "include", "tree/include", "include") is None
    assert [(p.location, p.message, p.key) for p in ctx.problems] == [(LOC, expected, "include")]


def test_a_symlink_loop_is_refused_where_written(reg, tree):
    (tree / "loop_a.yaml").symlink_to("loop_b.yaml")
    (tree / "loop_b.yaml").symlink_to("loop_a.yaml")
    ctx = Context(reg, [tree])
    assert ctx.find("loop_a.yaml", tree / "main.yaml", LOC, "extends", key="extends") is None
    assert [(p.location, p.message) for p in ctx.problems] == [
        (LOC, "extends path 'loop_a.yaml' cannot be followed: a symlink loop")]


def test_find_is_resolve_for_a_good_path(reg, tree):
    ctx = Context(reg, [tree])
    assert ctx.find("sub/part.yaml", tree / "main.yaml", LOC, "include") == (tree / "sub" / "part.yaml").resolve()
    assert ctx.problems == []


@pytest.mark.parametrize(("text", "where", "message"), [
    ("", "trees/empty.yaml", "the file is empty: a recipe, base or subtree is a mapping of top-level keys"),
    ("# only a comment\n\n", "trees/empty.yaml:1:1",
     "the file is empty apart from comments: a recipe, base or subtree is a mapping of top-level keys"),
    ("~\n", "trees/empty.yaml:1:1",
     "the file is empty apart from comments: a recipe, base or subtree is a mapping of top-level keys"),
])
def test_an_empty_file_is_a_problem_once(reg, tree, text, where, message):
    (tree / "empty.yaml").write_text(text)
    ctx = Context(reg, [tree])
    path = (tree / "empty.yaml").resolve()
    assert ctx.load(path) is None and ctx.load(path) is None
    assert [(str(p.location), p.message) for p in ctx.problems] == [(where, message)]


def test_tree_depth_is_bounded_and_reported_once(reg, tree, monkeypatch):
    monkeypatch.setattr(context_module, "MAX_TREE_DEPTH", 2)
    ctx = Context(reg, [tree])
    got = []
    for depth in (1, 2, 3, 3):
        ctx.depth = depth
        got.append(ctx.count_node(LOC))
    assert got == [True, True, False, False]
    assert [p.message for p in ctx.problems] == ["the tree is nested deeper than 2 levels (includes counted): refused"]


def test_shown_quotes_escapes_and_cuts():
    assert context_module.shown("a\tb") == "'a\\tb'"
    assert context_module.shown(5) == "5"
    long = context_module.shown("x" * 200)
    assert len(long) <= 60 and long.startswith("'xxx") and "..." in long
