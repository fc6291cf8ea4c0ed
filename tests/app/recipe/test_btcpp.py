"""The BehaviorTree.CPP v4 export: well-formed XML with the right node types, ports and
attributes, parsed back with xml.etree."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest
from py_trees.common import Status

from behaviours.base import Param, VfBehaviour
from behaviours.registry import Registry
from tests.app.recipe.conftest import make_registry
from vfgrasp_bt.app.recipe.btcpp import to_xml
from vfgrasp_bt.app.recipe.loader import load_recipe
from vfgrasp_bt.core.types import Pose


class Aim(VfBehaviour):
    """Aim somewhere, or straight ahead when no target is given."""

    tag = "aim"
    params = (Param("target", Pose, None, doc="where to aim (unset: straight ahead)"),
              Param("gain", float, 1.0, "1", (0.0, 2.0), "loop gain"))

    def update(self) -> Status:
        return Status.SUCCESS


RECIPE = """\
recipe: demo
description: A demo of every mapping.
tree:
  sequence:
    memory: true
    children:
      - sequence:
          memory: false
          children: [{capture: {}}]
      - selector: {memory: true, children: [{detect: {attempts: 3}}]}
      - selector: {memory: false, children: [{scripted: {}}]}
      - parallel: {policy: success_on_all, children: [{watch: {}}]}
      - parallel: {policy: success_on_one, children: [{watch: {name: w2}}]}
      - retry:
          attempts: 4
          child:
            grip:
              speed: 0.5
              thresholds: {ifg1: 3.0}
      - timeout: {duration_s: 2.5, child: {go: {to: {x_mm: 250, y_mm: 0, z_mm: 120, r_deg: 0}}}}
      - repeat: {count: 2, child: {scripted: {name: again}}}
      - one_shot: {child: {scripted: {name: once}}}
      - running_is_success: {child: {scripted: {name: rs}}}
      - inverter: {child: {decide: {}}}
      - include: subtrees/prep.yaml
        with: {n: 7}
      - aim: {}
"""
PREP = """\
subtree: prep
params: {n: null}
tree:
  sequence:
    memory: true
    children:
      - detect: {attempts: $n}
"""


@pytest.fixture
def registry() -> Registry:
    reg = make_registry()
    reg.add(Aim, "tests")
    return reg


@pytest.fixture
def xml_root(write, registry) -> ET.Element:
    write("trees/subtrees/prep.yaml", PREP)
    recipe = load_recipe(write("trees/demo.yaml", RECIPE), registry=registry)
    text = to_xml(recipe, registry)
    assert text.endswith("\n")
    return ET.fromstring(text)


def main_children(root: ET.Element) -> list[ET.Element]:
    (tree,) = root.findall("BehaviorTree")
    (top,) = list(tree)
    return list(top)


def test_root_declares_v4_and_the_main_tree(xml_root):
    assert xml_root.tag == "root"
    assert xml_root.attrib == {"BTCPP_format": "4", "main_tree_to_execute": "demo"}
    (tree,) = xml_root.findall("BehaviorTree")
    assert tree.attrib == {"ID": "demo", "_description": "A demo of every mapping."}
    assert [el.tag for el in xml_root] == ["BehaviorTree", "TreeNodesModel"]


def test_controls_map_to_their_btcpp_nodes(xml_root):
    (tree,) = xml_root.findall("BehaviorTree")
    assert next(iter(tree)).tag == "Sequence"
    assert [el.tag for el in main_children(xml_root)] == [
        "ReactiveSequence", "Fallback", "ReactiveFallback", "Parallel", "Parallel", "RetryUntilSuccessful",
        "Timeout", "Repeat", "RunOnce", "running_is_success", "Inverter", "Sequence", "aim"]


def test_control_attributes(xml_root):
    kids = main_children(xml_root)
    assert kids[3].attrib == {"name": "sequence[3]/parallel", "success_count": "-1", "failure_count": "1"}
    assert kids[4].get("success_count") == "1"
    assert kids[5].get("num_attempts") == "4"
    assert kids[6].get("msec") == "2500"
    assert kids[7].get("num_cycles") == "2"
    assert kids[8].get("then_skip") == "false"
    assert kids[10].attrib == {"name": "sequence[10]/inverter"}


def test_behaviours_carry_their_parameters_as_attributes(xml_root):
    kids = main_children(xml_root)
    (detect,) = list(kids[1])
    assert detect.tag == "detect"
    assert detect.attrib == {"name": "sequence[1]/selector[0]/detect", "attempts": "3"}
    (grip,) = list(kids[5])
    assert grip.get("speed") == "0.5" and grip.get("force_n") == "5.0" and grip.get("mode") == "soft"
    assert grip.get("thresholds").startswith("json:")
    assert json.loads(grip.get("thresholds").removeprefix("json:")) == {
        "ifg1": 3.0, "ifg2": 6.0, "ifg3": 0.8, "ifg4": 0.15}
    (go,) = list(kids[6])
    assert go.get("to") == "250.0;0.0;120.0;0.0"


def test_an_unset_optional_parameter_is_left_out(xml_root):
    aim = main_children(xml_root)[-1]
    assert aim.attrib == {"name": "sequence[12]/aim", "gain": "1.0"}


def test_user_names_and_leaf_structure(xml_root):
    kids = main_children(xml_root)
    assert next(iter(kids[4])).get("name") == "sequence[4]/parallel[0]/w2"
    assert all(len(list(el)) == 1 for el in kids[5:11])  # decorators hold one child
    for el in xml_root.iter():
        if el.tag in ("capture", "detect", "scripted", "watch", "grip", "go", "decide", "aim"):
            assert list(el) == []


def test_an_included_subtree_is_inlined_with_its_values(xml_root):
    prep = main_children(xml_root)[11]
    assert prep.get("name") == "sequence[11]/prep/sequence"
    (detect,) = list(prep)
    assert detect.attrib == {"name": "sequence[11]/prep/sequence[0]/detect", "attempts": "7"}
    assert xml_root.find(".//SubTree") is None


def test_nodes_model_declares_each_used_behaviour_once_with_ports(xml_root, registry):
    model = xml_root.find("TreeNodesModel")
    actions = {el.get("ID"): el for el in model.findall("Action")}
    assert sorted(actions) == ["aim", "capture", "decide", "detect", "go", "grip", "scripted", "watch"]
    assert len(model.findall("Action")) == len(actions)
    for tag, el in actions.items():
        ports = el.findall("input_port")
        assert [p.get("name") for p in ports] == [p.name for p in registry.get(tag).params]
    grip = {p.get("name"): p for p in actions["grip"].findall("input_port")}
    assert grip["speed"].attrib == {"name": "speed", "default": "0.25"}
    assert grip["speed"].text == "closing speed (1/s)"
    assert grip["mode"].text == "grip style"
    go = actions["go"].find("input_port")
    assert "default" not in go.attrib and go.text == "target pose"  # required: no default
    aim = {p.get("name"): p for p in actions["aim"].findall("input_port")}
    assert "default" not in aim["target"].attrib
    assert aim["gain"].text == "loop gain"  # a dimensionless unit is not shown


def test_only_decorators_btcpp_lacks_are_declared(xml_root):
    model = xml_root.find("TreeNodesModel")
    assert [el.get("ID") for el in model.findall("Decorator")] == ["running_is_success"]
    assert model.findall("Control") == []


def test_a_tiny_recipe_without_description(write, registry):
    recipe = load_recipe(write("trees/t.yaml", "recipe: t\ntree: {scripted: {script: RS}}\n"), registry=registry)
    root = ET.fromstring(to_xml(recipe, registry))
    tree = root.find("BehaviorTree")
    assert "_description" not in tree.attrib
    (leaf,) = list(tree)
    assert leaf.attrib == {"name": "scripted", "script": "RS"}
