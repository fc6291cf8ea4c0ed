"""The generated behaviour reference: every registered behaviour and control, every declared
parameter with its type, default, unit and range, and the blackboard keys."""

from __future__ import annotations

import pytest

from behaviours.registry import default_registry
from tests.app.recipe.conftest import make_registry
from vfgrasp_bt.app.recipe.controls import CONTROLS
from vfgrasp_bt.app.recipe.reference import as_markdown, as_text, reference
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.params import type_name


@pytest.fixture(scope="module")
def builtin():
    reg = default_registry()
    assert not getattr(reg, "problems", []), reg.problems
    return reg, reference(reg)


def test_every_registered_behaviour_and_control_is_listed(builtin):
    reg, ref = builtin
    assert [b["tag"] for b in ref["behaviours"]] == reg.tags()
    assert len(reg.tags()) >= 10
    assert [c["tag"] for c in ref["controls"]] == list(CONTROLS)
    assert {k["path"] for k in ref["keys"]} == set(K.SCHEMA)


def test_every_declared_parameter_is_in_the_data_with_unit_and_range(builtin):
    reg, ref = builtin
    for b in ref["behaviours"]:
        cls = reg.get(b["tag"])
        assert b["doc"] == cls.summary() and b["doc"], b["tag"]
        assert [p["name"] for p in b["params"]] == [p.name for p in cls.params]
        for p, decl in zip(b["params"], cls.params, strict=True):
            assert p["unit"] == ("" if decl.unit == "1" else decl.unit)
            assert p["range"] == decl.describe_range()
            assert p["type"] == type_name(decl.type)
            assert p["required"] == decl.required
        assert b["reads"] == list(cls.reads) and b["writes"] == list(cls.writes)


def test_text_has_a_line_for_every_parameter_with_unit_and_range(builtin):
    _, ref = builtin
    lines = as_text(ref).splitlines()
    for b in [*ref["behaviours"], *ref["controls"]]:
        start = next(i for i, line in enumerate(lines) if line.startswith(f"{b['tag']}: "))
        block = lines[start + 1:start + 1 + len(b["params"])]
        for p, line in zip(b["params"], block, strict=True):
            assert line.startswith(f"    {p['name']}: {p['type']}"), (b["tag"], line)
            if p["unit"]:
                assert f"[{p['unit']}]" in line, (b["tag"], line)
            if p["range"]:
                assert f" range {p['range']}" in line, (b["tag"], line)
            assert line.endswith(p["doc"]), (b["tag"], line)


def test_markdown_has_a_row_for_every_parameter(builtin):
    _, ref = builtin
    md = as_markdown(ref)
    assert md.startswith("# Behaviour reference\n")
    for b in [*ref["behaviours"], *ref["controls"]]:
        assert f"### `{b['tag']}`" in md
        for p in b["params"]:
            rows = [r for r in md.splitlines() if r.startswith(f"| `{p['name']}` |")]
            assert any(p["unit"].replace("|", "\\|") in r and p["range"].replace("|", "\\|") in r for r in rows), \
                (b["tag"], p["name"])
    for k in ref["keys"]:
        assert f"| `{k['path']}` |" in md


def test_text_format_on_a_small_registry():
    text = as_text(reference(make_registry()))
    assert ("grip: Squeeze until the grasp indices say stop.\n"
            "    speed: float [1/s] = 0.25 1/s range 0.01..2 1/s  closing speed\n"
            "    force_n: float [N] = 5.0 N range 0..20 N  force limit\n") in text
    assert "    mode: str = soft range soft | firm  grip style\n" in text
    assert "go: Move somewhere.\n    to: pose = required  target pose\n    uses: arm\n" in text
    assert "detect: Find the object's colour model.\n    attempts: int = 5 range 1..100  frames tried\n" in text
    assert "    reads: /scene/background\n    writes: /object/model\n    uses: camera\n" in text
    assert "retry: Re-run the child after a failure, up to `attempts` runs in all. (takes child)\n" in text
    assert "    memory: bool = required  true: resume" in text
    assert text.splitlines().count("blackboard keys:") == 1


def test_markdown_escapes_pipes_in_cells():
    md = as_markdown(reference(make_registry()))
    assert "| `mode` | str | soft |  | soft \\| firm | grip style |" in md
    assert "| `speed` | float | 0.25 1/s | 1/s | 0.01..2 1/s | closing speed |" in md
    assert "Takes `children:`." in md
