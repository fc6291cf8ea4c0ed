"""registry: tags, declaration checks, and a behaviour from a separately installed package (a real
entry point in a dist-info on sys.path) used from YAML, validated and ticked."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from py_trees.common import Status

from behaviours import registry as registry_module
from behaviours.base import Param, VfBehaviour
from behaviours.registry import ENTRY_POINT_GROUP, Registry, default_registry
from vfgrasp_bt.app.cli import main
from vfgrasp_bt.app.recipe.builder import build_tree
from vfgrasp_bt.app.recipe.loader import load_recipe

PLUGIN = '''
from py_trees.common import Status
from behaviours.base import Param, VfBehaviour

class Sprinkle(VfBehaviour):
    """Sprinkle seasoning (a stage from another package)."""

    tag = "sprinkle"
    params = (Param("grams", float, 1.0, "g", (0.0, 50.0), "how much seasoning"),)

    def update(self):
        self.feedback_message = f"{self.p.grams:g} g"
        return Status.SUCCESS
'''


@pytest.fixture
def plugin(tmp_path: Path):
    site = tmp_path / "site"
    site.mkdir()
    (site / "vf_sprinkle.py").write_text(PLUGIN)
    (site / "broken_stage.py").write_text("raise ImportError('needs a missing SDK')\n")
    info = site / "vf_sprinkle-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: vf-sprinkle\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        f"[{ENTRY_POINT_GROUP}]\nsprinkle = vf_sprinkle:Sprinkle\nbroken = broken_stage\n")
    sys.path.insert(0, str(site))
    saved = registry_module._default
    try:
        yield default_registry(reload=True)
    finally:
        sys.path.remove(str(site))
        for m in ("vf_sprinkle", "broken_stage"):
            sys.modules.pop(m, None)
        registry_module._default = saved


def test_a_plugin_behaviour_is_used_from_yaml_validated_and_ticked(plugin, tmp_path, capsys):
    assert plugin.get("sprinkle") is not None and plugin.origins["sprinkle"].startswith("plugin sprinkle")
    assert plugin.problems == ["behaviour plugin broken (broken_stage) failed to load: needs a missing SDK"]
    recipe = tmp_path / "season.yaml"
    recipe.write_text("recipe: season\ntree: {sprinkle: {grams: 0.5}}\n")
    assert main(["validate", str(recipe)]) == 0
    bad = tmp_path / "bad.yaml"
    bad.write_text("recipe: bad\ntree: {sprinkle: {grams: 80}}\n")
    assert main(["validate", str(bad)]) == 1
    assert "tree/sprinkle: grams: 80 g is above the maximum 50 g" in capsys.readouterr().err
    root = build_tree(load_recipe(recipe))
    root.tick_once()
    assert root.status == Status.SUCCESS and root.feedback_message == "0.5 g"


class Good(VfBehaviour):
    """Fine."""

    tag = "good"
    params = (Param("n", int, 1, "1", (0, 3), "count"),)


def test_declaration_problems_are_refused():
    class NoDoc(VfBehaviour):
        tag = "nodoc"
        params = (Param("x", float, 1.0),)

    class BadDefault(VfBehaviour):
        tag = "baddefault"
        params = (Param("x", float, 9.0, "s", (0, 1), "x"),)

    reg = Registry()
    reg.add(Good)
    with pytest.raises(TypeError, match=r"NoDoc.x: parameter has no doc"):
        reg.add(NoDoc)
    with pytest.raises(TypeError, match=r"BadDefault.x: the default 9.0 is not valid: x: 9 s is above the maximum 1 s"):
        reg.add(BadDefault)


def test_a_tag_is_taken_once():
    class Other(VfBehaviour):
        """Other."""

        tag = "good"

    reg = Registry()
    reg.add(Good, "here")
    reg.add(Good, "here")  # the same class again is fine
    with pytest.raises(TypeError, match=r"behaviour tag 'good' from there is already taken"):
        reg.add(Other, "there")


def test_built_ins_load_without_problems():
    reg = default_registry()
    assert reg.problems == [] and "wait" in reg.tags()
