"""`vfgrasp validate`: every problem of every file with file:line:column, exit 1; 0 when all good."""

from __future__ import annotations

import json
from pathlib import Path

from vfgrasp_bt.app.cli import main
from vfgrasp_bt.app.recipe.paths import trees_root

HERE = Path(__file__).parent


def test_three_mistakes_one_in_an_included_file_are_all_listed(capsys, monkeypatch):
    monkeypatch.chdir(HERE)
    assert main(["validate", "three_mistakes/recipe.yaml"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "error: three_mistakes/recipe.yaml:2:49 limits.max_closure: 1.2 is above the maximum 1",
        "error: three_mistakes/recipe.yaml:8:9 tree/sequence[1]/wiat: unknown behaviour 'wiat' "
        "(did you mean 'wait'?)",
        "error: three_mistakes/subtrees/approach.yaml:3:59 tree/sequence[0]/approach/move: speed_mm_s: "
        "2000 mm/s is above the maximum 1000 mm/s",
        "3 problems in 1 of 1 file",
    ]


def test_json_output_carries_positions(capsys, monkeypatch):
    monkeypatch.chdir(HERE)
    assert main(["validate", "--json", "three_mistakes/recipe.yaml"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] is False
    probs = out["files"][0]["problems"]
    assert [(p["file"], p["line"], p["column"], p["key"]) for p in probs] == [
        ("three_mistakes/recipe.yaml", 2, 49, "limits.max_closure"),
        ("three_mistakes/recipe.yaml", 8, 9, "wiat"),
        ("three_mistakes/subtrees/approach.yaml", 3, 59, "speed_mm_s"),
    ]


def test_globs_validate_recipes_subtrees_and_bases(tmp_path, capsys, monkeypatch):
    (tmp_path / "trees/base").mkdir(parents=True)
    (tmp_path / "trees/subtrees").mkdir()
    (tmp_path / "trees/base/b.yaml").write_text("limits: {max_closure: 0.8}\n")
    (tmp_path / "trees/subtrees/s.yaml").write_text("subtree: s\nparams: {d: 0.1}\ntree: {wait: {duration_s: $d}}\n")
    (tmp_path / "trees/r.yaml").write_text("recipe: r\nextends: base/b.yaml\ntree: {include: subtrees/s.yaml}\n")
    monkeypatch.chdir(tmp_path)
    assert main(["validate", "trees/**/*.yaml"]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "trees/base/b.yaml: ok (base (no tree, for extends))",
        "trees/r.yaml: ok (recipe 'r', 1 nodes)",
        "trees/subtrees/s.yaml: ok (subtree, 1 nodes)",
    ]


def test_a_glob_matching_nothing_is_an_error(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["validate", "nothing/**/*.yaml"]) == 1
    assert capsys.readouterr().err.splitlines()[0] == "error: nothing/**/*.yaml no file matches this pattern"


def hostile(tmp_path: Path) -> dict[str, Path]:
    d = tmp_path / "trees"
    d.mkdir()
    files = {
        "laughs": "recipe: l\na: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
            f"{n}: &{n} [{', '.join(['*' + p] * 9)}]\n" for p, n in zip("abcdefgh", "bcdefghi", strict=True))
        + "tree: {wait: {}}\n",
        "pyobject": "recipe: p\ntree: !!python/object/apply:os.system ['echo pwned']\n",
        "passwd": "recipe: e\ntree: {include: /etc/passwd}\n",
        "dotdot": "recipe: e\ntree: {include: ../../x.yaml}\n",
        "self": "recipe: s\ntree: {include: self.yaml}\n",
    }
    out = {}
    for name, text in files.items():
        (d / f"{name}.yaml").write_text(text)
        out[name] = d / f"{name}.yaml"
    big = d / "big.yaml"
    with big.open("wb") as f:
        f.write(b"recipe: big\n" + b" " * (50 * 1024 * 1024))
    out["big"] = big
    return out


def test_hostile_corpus_is_refused_with_one_clear_line_each(tmp_path, capsys, monkeypatch):
    files = hostile(tmp_path)
    monkeypatch.chdir(tmp_path)
    expected = {
        "laughs": "error: trees/laughs.yaml:7:16 f[2]: more than 250000 YAML nodes with the aliases expanded: "
                  "refused (alias expansion can exhaust memory)",
        "pyobject": "error: trees/pyobject.yaml:2:7 YAML tag not allowed: tag "
                    "'tag:yaml.org,2002:python/object/apply:os.system' (only plain data is accepted)",
        "passwd": "error: trees/passwd.yaml:2:17 tree/include: include path '/etc/passwd' is absolute: give a "
                  f"path relative to the recipe (inside the recipe roots trees/ and {trees_root()}/)",
        "dotdot": "error: trees/dotdot.yaml:2:17 tree/include: include path '../../x.yaml' is outside the "
                  f"recipe roots trees/ and {trees_root()}/ (includes and extends must stay inside them)",
        "self": "error: trees/self.yaml:2:17 tree/include: include cycle: trees/self.yaml -> trees/self.yaml",
        "big": "error: trees/big.yaml file is 52.4 MB, over the 1.0 MB limit for YAML files",
    }
    for name, path in files.items():
        assert main(["validate", str(path.relative_to(tmp_path))]) == 1, name
        captured = capsys.readouterr()
        lines = captured.err.splitlines()
        assert lines[0] == expected[name]
        assert lines[1:] == ["1 problem in 1 of 1 file"]
        assert "Traceback" not in captured.err + captured.out


def test_a_file_of_many_mistakes_prints_fifty_a_count_line_and_the_true_total(tmp_path, capsys):
    recipe = tmp_path / "trees" / "many.yaml"
    recipe.parent.mkdir()
    recipe.write_text("recipe: many\ntree: {wait: {}}\n" + "".join(f"k{i}: 1\n" for i in range(80)))
    assert main(["validate", str(recipe)]) == 1
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 52
    assert lines[50] == (f"error: {recipe}:53:1 ... and 30 more problems from here on, not shown "
                         "(fix the 50 above first)")
    assert lines[51] == "80 problems in 1 of 1 file"
