"""`vfgrasp behaviours`: the reference from the declarations, every parameter with unit and range."""

from __future__ import annotations

import json

from behaviours.registry import default_registry
from vfgrasp_bt.app.cli import main
from vfgrasp_bt.app.recipe.controls import CONTROLS


def test_text_documents_every_parameter_with_unit_and_range(capsys):
    assert main(["behaviours"]) == 0
    out = capsys.readouterr().out
    assert "    duration_s: float [s] = 0.5 s range 0..600 s  how long to wait" in out
    assert "retry: Re-run the child after a failure, up to `attempts` runs in all. (takes child)" in out
    for tag, cls in default_registry().classes.items():
        assert f"{tag}: " in out
        for p in cls.params:
            assert f"    {p.name}: " in out


def test_markdown_has_a_row_per_parameter(capsys):
    assert main(["behaviours", "--markdown"]) == 0
    out = capsys.readouterr().out
    assert "| `duration_s` | float | 0.5 s | s | 0..600 s | how long to wait |" in out
    assert "### `timeout`" in out and "| `/camera/frame` |" in out


def test_json_lists_behaviours_controls_and_keys(capsys):
    assert main(["behaviours", "--json"]) == 0
    ref = json.loads(capsys.readouterr().out)
    assert {b["tag"] for b in ref["behaviours"]} == set(default_registry().tags())
    assert {c["tag"] for c in ref["controls"]} == set(CONTROLS)
    move = next(b for b in ref["behaviours"] if b["tag"] == "move")
    assert move["uses"] == ["arm"]
    speed = next(p for p in move["params"] if p["name"] == "speed_mm_s")
    assert speed["unit"] == "mm/s" and speed["range"] == "1..1000 mm/s"
