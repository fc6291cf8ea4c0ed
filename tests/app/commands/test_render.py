"""`vfgrasp render`: unicode in the terminal; svg, png, dot with the data flow; BT.CPP XML; a
missing Graphviz is one line naming what to install."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from vfgrasp_bt.app.cli import main

RECIPE = """\
recipe: pick
tree:
  sequence:
    memory: true
    children:
      - wait: {duration_s: 0.1}
      - retry:
          attempts: 2
          child: {move: {to: {x_mm: 250, y_mm: 0, z_mm: 120}}}
"""


@pytest.fixture
def recipe(tmp_path: Path) -> Path:
    p = tmp_path / "trees" / "pick.yaml"
    p.parent.mkdir()
    p.write_text(RECIPE)
    return p


def test_unicode_tree_in_the_terminal(recipe, capsys):
    assert main(["render", str(recipe)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("pick  (") and lines[0].endswith("pick.yaml)")
    assert lines[1:] == ["└── {-} sequence  memory",
                         "    ├── --> wait  duration_s=0.1",
                         "    └── -^- retry  attempts=2",
                         "        └── --> move  to=(250, 0, 120, 0)"]


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' is not installed")
@pytest.mark.parametrize("suffix,magic", [(".svg", b"<svg"), (".png", b"\x89PNG")])
def test_svg_and_png_are_written(recipe, tmp_path, suffix, magic, capsys):
    out = tmp_path / f"tree{suffix}"
    assert main(["render", str(recipe), "--out", str(out)]) == 0
    assert magic in out.read_bytes()[:400]
    assert capsys.readouterr().out.strip() == f"wrote {out}"


def test_dot_needs_no_graphviz(recipe, tmp_path, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    out = tmp_path / "tree.dot"
    assert main(["render", str(recipe), "--out", str(out)]) == 0
    assert '"sequence[1]/retry/move"' in out.read_text()


def test_the_keys_sense_and_perceive_provide_on_request(tmp_path):
    recipe = tmp_path / "trees" / "open.yaml"
    recipe.parent.mkdir()
    recipe.write_text("recipe: open\ntree: {release: {}}\n")
    out = tmp_path / "tree.dot"
    assert main(["render", str(recipe), "--out", str(out)]) == 0
    assert '"/hand/state"' not in out.read_text()
    assert main(["render", str(recipe), "--out", str(out), "--implicit-keys"]) == 0
    assert '"/hand/state"' in out.read_text()


def test_missing_dot_is_one_line_naming_the_package(recipe, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    assert main(["render", str(recipe), "--out", str(tmp_path / "t.svg")]) == 2
    assert capsys.readouterr().err.splitlines() == [
        "error: rendering .svg needs Graphviz's 'dot' program, which is not installed: "
        "apt-get install -y graphviz (or write a .dot file)"]


def test_btcpp_xml(recipe, tmp_path):
    out = tmp_path / "tree.xml"
    assert main(["render", str(recipe), "--out", str(out)]) == 0
    root = ET.parse(out).getroot()
    assert root.get("BTCPP_format") == "4"
    seq = root.find("BehaviorTree/Sequence")
    assert seq is not None and seq.get("name") == "sequence"
    retry = seq.find("RetryUntilSuccessful")
    move = retry.find("Action")
    assert retry.get("num_attempts") == "2" and (move.get("ID"), move.get("to")) == ("move", "250.0;0.0;120.0;0.0")
    assert {a.get("ID") for a in root.find("TreeNodesModel")} == {"wait", "move"}


def test_unknown_format_is_refused(recipe, tmp_path, capsys):
    assert main(["render", str(recipe), "--out", str(tmp_path / "t.jpg")]) == 1
    assert "use .svg, .png, .dot or .xml" in capsys.readouterr().out
