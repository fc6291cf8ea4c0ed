"""yamlsafe: positions of keys, values and items; refusals, each one line with file:line:col."""

from __future__ import annotations

import re

import pytest

from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import FileProblem, Location
from vfgrasp_bt.core.yamlsafe import LocDict, LocList, load_file, load_text, loc_of

ONE_LINE_WITH_POSITION = re.compile(r"^\S+:\d+:\d+ [^\n]+$")

DOC = """\
name: sausage
limits:
  max_current_ma: 400
stages:
  - move: {to: {x_mm: 1, y_mm: 2, z_mm: 3}}
  - wait:
      duration_s: 0.5
"""


def problem_of(text: str, file: str = "t.yaml", **kw) -> str:
    with pytest.raises(FileProblem) as e:
        load_text(text, file, **kw)
    assert len(e.value.problems) == 1
    msg = str(e.value)
    assert "\n" not in msg
    return msg


def test_positions_of_keys_values_and_items():
    d = load_text(DOC, "trees/s.yaml")
    assert isinstance(d, LocDict)
    assert d == {"name": "sausage", "limits": {"max_current_ma": 400},
                 "stages": [{"move": {"to": {"x_mm": 1, "y_mm": 2, "z_mm": 3}}}, {"wait": {"duration_s": 0.5}}]}
    assert d.loc == Location("trees/s.yaml", 1, 1)
    assert d.key_loc("name") == Location("trees/s.yaml", 1, 1)
    assert d.value_loc("name") == Location("trees/s.yaml", 1, 7)
    assert d["limits"].key_loc("max_current_ma") == Location("trees/s.yaml", 3, 3)
    assert d["limits"].value_loc("max_current_ma") == Location("trees/s.yaml", 3, 19)
    stages = d["stages"]
    assert isinstance(stages, LocList)
    assert stages.item_loc(0) == Location("trees/s.yaml", 5, 5)
    assert stages.item_loc(1) == Location("trees/s.yaml", 6, 5)
    flow = stages[0]["move"]["to"]
    assert isinstance(flow, LocDict)
    assert flow.key_loc("y_mm") == Location("trees/s.yaml", 5, 26)
    assert flow.value_loc("y_mm") == Location("trees/s.yaml", 5, 32)
    assert stages[1]["wait"].value_loc("duration_s") == Location("trees/s.yaml", 7, 19)


def test_fallback_locations_and_loc_of():
    d = load_text(DOC, "s.yaml")
    assert d.key_loc("missing") == d.loc
    assert d.value_loc("missing") == d.loc
    assert d["stages"].item_loc(99) == d["stages"].loc
    assert loc_of(d) == d.loc
    assert loc_of(d, "limits") == Location("s.yaml", 3, 3)
    assert loc_of(d["stages"], 1) == Location("s.yaml", 6, 5)
    assert loc_of({"a": 1}, "a") == Location("<memory>")
    assert LocDict(a=1).loc == Location("<memory>")


def test_scalars_and_empty_documents():
    assert load_text("") is None
    assert load_text("3") == 3
    assert load_text("a: [1, 2.5, yes, null, '7']") == {"a": [1, 2.5, True, None, "7"]}


def test_duplicate_key():
    msg = problem_of("a: 1\nb: 2\na: 3\n")
    assert msg == "t.yaml:3:1 duplicate key 'a' (first at line 1)"


def test_duplicate_key_in_flow_mapping_reports_key_name():
    with pytest.raises(FileProblem) as e:
        load_text("{x: 1, x: 2}", "t.yaml")
    assert str(e.value) == "t.yaml:1:8 duplicate key 'x' (first at line 1)"
    assert e.value.problems[0].key == "x"


def test_merge_keys_may_be_overridden():
    d = load_text("base: &b {x: 1, y: 3}\nd:\n  <<: *b\n  x: 2\n", "t.yaml")
    assert d["d"] == {"x": 2, "y": 3}
    assert d["d"].key_loc("x") == Location("t.yaml", 4, 3)
    assert d["d"].key_loc("y") == Location("t.yaml", 1, 17)  # where the merged value was written


def test_merge_keys_explicit_duplicate_still_refused():
    msg = problem_of("d:\n  <<: [{x: 1}, {x: 5, z: 1}]\n  x: 2\n  x: 3\n")
    assert msg == "t.yaml:4:3 duplicate key 'x' (first at line 3)"


def test_unhashable_key():
    assert problem_of("? [1, 2]\n: 3\n") == "t.yaml:1:3 a mapping key must be a plain value"


@pytest.mark.parametrize("tag", [
    "!!python/object/apply:os.system ['echo hi']",
    "!!python/name:os.system",
    "!!python/object:collections.OrderedDict {}",
    "!custom 1",
])
def test_object_tags_refused(tag):
    msg = problem_of(f"steps:\n  - {tag}\n")
    assert msg.startswith("t.yaml:2:5 YAML tag not allowed: tag '")
    assert msg.endswith("(only plain data is accepted)")


def test_billion_laughs_refused_from_its_expanded_size():
    lines = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for prev, name in zip("abcdefgh", "bcdefghi", strict=True):
        lines.append(f"{name}: &{name} [{', '.join(['*' + prev] * 9)}]")
    msg = problem_of("\n".join(lines) + "\n")
    # 9 ** 5 lists of lol on line 6 pass the node bound at the third alias of the sixth level
    assert msg == ("t.yaml:6:16 f[2]: more than 250000 YAML nodes with the aliases expanded: refused "
                   "(alias expansion can exhaust memory)")


def test_a_bomb_under_the_alias_count_is_refused_by_its_size():
    lines = ["a: &a [lol, lol, lol, lol, lol, lol, lol]"]
    for prev, name in zip("abcdefg", "bcdefgh", strict=True):
        lines.append(f"{name}: &{name} [{', '.join(['*' + prev] * 7)}]")
    text = "\n".join(lines) + "\n"
    assert text.count("*") == 49 < yamlsafe.MAX_ALIASES
    assert problem_of(text).startswith("t.yaml:7:8 g[0]: more than 250000 YAML nodes with the aliases expanded")


def test_text_bomb_refused_from_its_expanded_characters():
    text = f"a: &a {'x' * 40_000}\nb: [{', '.join(['*a'] * 60)}]\n"
    msg = problem_of(text)
    assert msg.startswith("t.yaml:2:") and "b[48]: more than 2.0 MB of text with the aliases expanded: refused" in msg


def test_nesting_through_an_alias_is_bounded():
    deep = "[" * 60 + "]" * 60
    msg = problem_of(f"a: &a {deep}\nb: {'[' * 50}*a{']' * 50}\n")
    assert msg.startswith("t.yaml:2:54 b[0]") and "nesting deeper than 100 levels with alias *a expanded" in msg


def test_recursive_alias_refused():
    assert problem_of("a: &a [1, *a]\n") == ("t.yaml:1:11 a[1]: alias *a inside the node it refers to: refused "
                                            "(a recursive structure)")


@pytest.mark.parametrize(("text", "expected"), [
    ("version: !!int 1.5", "t.yaml:1:10 version: YAML tag !!int does not fit the value '1.5'"),
    ("version: !!float abc", "t.yaml:1:10 version: YAML tag !!float does not fit the value 'abc'"),
    ("version: !!bool hello", "t.yaml:1:10 version: YAML tag !!bool does not fit the value 'hello'"),
    ("a: {b: !!map abc}", "t.yaml:1:8 a.b: YAML tag !!map does not fit the value 'abc'"),
    ("a: [1, !!map [a, b]]", "t.yaml:1:8 a[1]: YAML tag !!map does not fit a list"),
    ("a: !!seq abc", "t.yaml:1:4 a: YAML tag !!seq does not fit the value 'abc'"),
    ("a: !!seq {x: 1}", "t.yaml:1:4 a: YAML tag !!seq does not fit a mapping"),
    ("a: !!str {x: 1}", "t.yaml:1:4 a: YAML tag !!str does not fit a mapping"),
    ("a: !!timestamp soon", "t.yaml:1:4 a: YAML tag !!timestamp does not fit the value 'soon'"),
    ("a: !!int [1]", "t.yaml:1:4 a: YAML tag !!int does not fit a list"),
])
def test_a_tag_on_the_wrong_value_is_refused_at_the_value(text, expected):
    assert problem_of(text) == expected


def test_an_integer_python_cannot_read_is_refused_at_the_value():
    msg = problem_of("a:\n  b: " + "9" * 5000 + "\n")
    assert msg.startswith("t.yaml:2:6 a.b: cannot read the value '99999")
    assert "as int (Exceeds the limit" in msg


def test_merge_problems_and_a_bare_merge_sign():
    assert problem_of("a: {<<: 5}") == ("t.yaml:1:9 YAML error: while constructing a mapping expected a mapping "
                                        "or list of mappings for merging, but found scalar")
    assert load_text("a: <<\n") == {"a": "<<"}


def test_alias_limit_is_configurable_and_small_use_is_fine():
    text = "a: &x 5\nb: *x\nc: *x\n"
    assert load_text(text) == {"a": 5, "b": 5, "c": 5}
    assert problem_of(text, max_aliases=1).startswith("t.yaml:3:4 more than 1 YAML aliases")


@pytest.mark.parametrize(("text", "expected"), [
    ("a: [1, 2\n", "t.yaml:2:1 YAML syntax error: while parsing a flow sequence expected ',' or ']', "
                   "but got '<stream end>'"),
    ("a: b: c\n", "t.yaml:1:5 YAML syntax error: mapping values are not allowed here"),
    ("@a\n", "t.yaml:1:1 YAML syntax error: while scanning for the next token found character '@' that "
             "cannot start any token"),
    ("--- 1\n--- 2\n", "t.yaml:2:1 YAML syntax error: expected a single document in the stream but found "
                       "another document"),
])
def test_syntax_errors_are_one_line_with_position(text, expected):
    assert problem_of(text) == expected


def test_unprintable_character_is_one_line_with_position():
    # The reader refused this in the loader's constructor, outside the error handling: a traceback.
    assert problem_of("a: 1\nb: x\x07\n") == ("t.yaml:2:5 YAML syntax error: unacceptable character #x0007: "
                                              "special characters are not allowed")


def test_deep_nesting_refused_at_the_level_past_the_bound():
    msg = problem_of("[" * 5000 + "]" * 5000)
    assert msg.startswith("t.yaml:1:101 [0][0]") and msg.endswith("nesting deeper than 100 levels: refused")
    block = "".join(f"{'  ' * i}k{i}:\n" for i in range(120)) + "  " * 120 + "leaf\n"
    assert problem_of(block).startswith("t.yaml:101:201 k0.k1.k2")
    assert load_text("[" * 99 + "]" * 99) is not None


def test_load_file_positions_use_display_name(tmp_path):
    p = tmp_path / "r.yaml"
    p.write_text(DOC, encoding="utf-8")
    d = load_file(p, display="trees/r.yaml")
    assert d.value_loc("name") == Location("trees/r.yaml", 1, 7)
    assert load_file(p).loc.file == str(p)


def test_missing_file(tmp_path):
    with pytest.raises(FileProblem) as e:
        load_file(tmp_path / "nope.yaml", display="trees/nope.yaml")
    assert str(e.value) == "trees/nope.yaml file not found"


def test_directory_is_not_a_file(tmp_path):
    with pytest.raises(FileProblem) as e:
        load_file(tmp_path)
    assert str(e.value) == f"{tmp_path} not a regular file"


def test_size_limit(tmp_path):
    p = tmp_path / "big.yaml"
    p.write_text("a: " + "x" * 2_000_000 + "\n", encoding="utf-8")
    with pytest.raises(FileProblem) as e:
        load_file(p, display="big.yaml")
    assert str(e.value) == "big.yaml file is 2.0 MB, over the 1.0 MB limit for YAML files"
    with pytest.raises(FileProblem, match=r"over the 0\.0 MB limit"):
        load_file(tmp_path / "big.yaml", max_bytes=10)
    assert yamlsafe.MAX_BYTES == 1_000_000


def test_non_utf8(tmp_path):
    p = tmp_path / "latin1.yaml"
    p.write_bytes("name: caf\u00e9\n".encode("latin-1"))
    with pytest.raises(FileProblem) as e:
        load_file(p, display="latin1.yaml")
    assert str(e.value) == "latin1.yaml:1:10 not UTF-8 text: byte 0xe9 at byte offset 9 (save the file as UTF-8)"


def test_non_utf8_column_counts_characters_before_it(tmp_path):
    p = tmp_path / "mixed.yaml"
    p.write_bytes("a: caf\u00e9\nb: d\u00e9j\u00e0 \xff".encode("utf-8").replace(b"\xc3\xbf", b"\xff"))
    with pytest.raises(FileProblem) as e:
        load_file(p, display="mixed.yaml")
    assert str(e.value) == "mixed.yaml:2:9 not UTF-8 text: byte 0xff at byte offset 19 (save the file as UTF-8)"


def test_a_path_the_file_system_refuses_is_a_one_line_problem(tmp_path):
    with pytest.raises(FileProblem) as e:
        load_file(tmp_path / "a\0b.yaml", display="nul.yaml")
    assert str(e.value) == "nul.yaml cannot read: the path contains a NUL byte"
    with pytest.raises(FileProblem) as e:
        load_file(tmp_path / ("x" * 300 + ".yaml"), display="long.yaml")
    assert str(e.value) == "long.yaml cannot read: File name too long"
    loop = tmp_path / "loop.yaml"
    loop.symlink_to(loop)
    with pytest.raises(FileProblem) as e:
        load_file(loop, display="loop.yaml")
    assert str(e.value) == "loop.yaml cannot read: Too many levels of symbolic links"


def test_utf8_with_bom_and_non_ascii(tmp_path):
    p = tmp_path / "u.yaml"
    p.write_bytes("\ufeffname: caf\u00e9\n".encode())
    assert load_file(p) == {"name": "caf\u00e9"}


def test_every_refusal_is_one_line_with_file_line_col(tmp_path):
    bad = ["a: 1\na: 2", "a: !!python/object/apply:os.system [x]", "a: [", "x: \x01",
           "\n".join([f"k{i}: &a{i} {i}" for i in range(3)] + [f"r{i}: *a0" for i in range(70)])]
    for i, text in enumerate(bad):
        p = tmp_path / f"bad{i}.yaml"
        p.write_text(text, encoding="utf-8")
        with pytest.raises(FileProblem) as e:
            load_file(p, display=f"bad{i}.yaml")
        assert ONE_LINE_WITH_POSITION.match(str(e.value)), str(e.value)
        assert str(e.value).startswith(f"bad{i}.yaml:")
