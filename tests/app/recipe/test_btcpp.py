"""The BehaviorTree.CPP v4 export: well-formed XML with the right node types, ports and
attributes, parsed back with xml.etree (the shipped recipes are loaded by BT.CPP itself in
test_btcpp_load.py)."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest

from behaviours.base import Param, VfBehaviour
from behaviours.registry import Registry
from tests.app.recipe.conftest import Succeeds, make_registry
from vfgrasp_bt.app.recipe.btcpp import entry_name, key_ports, to_xml
from vfgrasp_bt.app.recipe.loader import load_recipe
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.types import Pose


class Ready(Succeeds):
    """Check that the grasp decision is there."""

    tag = "ready"
    kind = "condition"
    reads = (K.GRASP_DECISION,)


class Aim(Succeeds):
    """Aim somewhere, or straight ahead when no target is given."""

    tag = "aim"
    params = (Param("target", Pose, None, doc="where to aim (unset: straight ahead)"),
              Param("gain", float, 1.0, "1", (0.0, 2.0), "loop gain"))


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
      - grip: {name: grip}
      - ready: {}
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
    reg.add(Ready, "tests")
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
        "Timeout", "Repeat", "RunOnce", "Decorator", "Inverter", "Sequence", "Action", "Action", "Condition"]


def test_control_attributes(xml_root):
    kids = main_children(xml_root)
    assert kids[3].attrib == {"name": "parallel", "success_count": "-1", "failure_count": "1"}
    assert kids[4].get("success_count") == "1"
    assert kids[5].get("num_attempts") == "4"
    assert kids[6].get("msec") == "2500"
    assert kids[7].get("num_cycles") == "2"
    assert kids[8].get("then_skip") == "false"
    assert kids[9].attrib == {"ID": "running_is_success", "name": "running_is_success"}
    assert kids[10].attrib == {"name": "inverter"}


def test_names_are_short_and_unique(xml_root):
    names = [el.get("name") for el in xml_root.find("BehaviorTree").iter() if el.get("name")]
    assert len(names) == len(set(names))
    kids = main_children(xml_root)
    assert [kids[i].get("name") for i in (0, 1, 2, 3, 4)] == [
        "sequence_2", "selector", "selector_2", "parallel", "parallel_2"]
    assert [el.get("name") for el in kids[4]] == ["w2"]  # a recipe's `name:` label
    assert kids[11].get("name") == "prep"  # an included subtree's root is named after the subtree
    assert kids[13].get("name") == "grip_2"  # `name: grip` meets the tag of the earlier grip


def test_behaviours_carry_their_parameters_as_attributes(xml_root):
    kids = main_children(xml_root)
    (detect,) = list(kids[1])
    assert (detect.tag, detect.get("ID"), detect.get("name"), detect.get("attempts")) == (
        "Action", "detect", "detect", "3")
    (grip,) = list(kids[5])
    assert grip.get("speed") == "0.5" and grip.get("force_n") == "5.0" and grip.get("mode") == "soft"
    assert grip.get("thresholds").startswith("json:")
    assert json.loads(grip.get("thresholds").removeprefix("json:")) == {
        "ifg1": 3.0, "ifg2": 6.0, "ifg3": 0.8, "ifg4": 0.15}
    (go,) = list(kids[6])
    assert go.get("to") == "250.0;0.0;120.0;0.0"


def test_blackboard_keys_are_ports_remapped_to_entries(xml_root):
    kids = main_children(xml_root)
    (detect,) = list(kids[1])
    assert detect.get("scene_background") == "{scene_background}"  # reads /scene/background
    assert detect.get("object_model") == "{object_model}"  # writes /object/model
    (grip,) = list(kids[5])
    assert grip.get("grasp_decision") == "{grasp_decision}"
    ready = kids[14]
    assert ready.attrib == {"ID": "ready", "name": "ready", "grasp_decision": "{grasp_decision}"}


def test_an_unset_optional_parameter_is_left_out(xml_root):
    aim = main_children(xml_root)[12]
    assert aim.attrib == {"ID": "aim", "name": "aim", "gain": "1.0"}


def test_leaf_structure(xml_root):
    kids = main_children(xml_root)
    assert all(len(list(el)) == 1 for el in kids[5:11])  # decorators hold one child
    for el in xml_root.find("BehaviorTree").iter():
        if el.tag in ("Action", "Condition"):
            assert list(el) == []


def test_an_included_subtree_is_inlined_with_its_values(xml_root):
    prep = main_children(xml_root)[11]
    (detect,) = list(prep)
    assert (detect.get("name"), detect.get("attempts")) == ("detect_2", "7")
    assert xml_root.find(".//SubTree") is None


def test_nodes_model_declares_each_used_leaf_once_with_every_port(xml_root, registry):
    model = xml_root.find("TreeNodesModel")
    leaves = {el.get("ID"): el for el in model if el.tag in ("Action", "Condition")}
    assert sorted(leaves) == ["aim", "capture", "decide", "detect", "go", "grip", "ready", "scripted", "watch"]
    assert len([el for el in model if el.tag in ("Action", "Condition")]) == len(leaves)
    assert leaves["ready"].tag == "Condition" and leaves["grip"].tag == "Action"
    for tag, el in leaves.items():
        cls = registry.get(tag)
        ports = [p for p in el if p.tag.endswith("_port")]
        assert [p.get("name") for p in ports] == [p.name for p in cls.params] + [n for _, n, _ in key_ports(cls)]
        assert el.find("description").text == cls.summary()
    grip = {p.get("name"): p for p in leaves["grip"]}
    assert grip["speed"].attrib == {"name": "speed", "type": "double", "default": "0.25"}
    assert grip["speed"].text == "closing speed (1/s)"
    assert grip["mode"].text == "grip style" and grip["mode"].get("type") == "std::string"
    assert grip["grasp_decision"].tag == "output_port"
    assert grip["grasp_decision"].attrib == {
        "name": "grasp_decision", "type": "vfgrasp_bt.core.perception.ifg.GraspDecision", "default": "{grasp_decision}"}
    assert grip["grasp_decision"].text.startswith("blackboard /grasp/decision: which grasp index")
    detect = {p.get("name"): p.tag for p in leaves["detect"]}
    assert (detect["scene_background"], detect["object_model"]) == ("input_port", "output_port")
    go = leaves["go"].find("input_port")
    assert go.attrib == {"name": "to", "type": "Pose"} and go.text == "target pose"  # required: no default
    aim = {p.get("name"): p for p in leaves["aim"]}
    assert "default" not in aim["target"].attrib
    assert aim["gain"].text == "loop gain"  # a dimensionless unit is not shown


def test_a_key_read_and_written_is_an_inout_port():
    class Count(VfBehaviour):
        """Count up."""

        tag = "count"
        reads = (K.REGRASP_COUNT, K.CAMERA_FRAME)
        writes = (K.REGRASP_COUNT,)

    assert key_ports(Count) == [("inout_port", "grasp_regrasp_count", K.REGRASP_COUNT),
                                ("input_port", "camera_frame", K.CAMERA_FRAME)]


def test_a_port_name_taken_by_a_parameter_is_refused():
    class Clash(VfBehaviour):
        """Clash."""

        tag = "clash"
        params = (Param("camera_frame", int, 1, doc="a parameter named like a key's port"),)
        reads = (K.CAMERA_FRAME,)

    with pytest.raises(ValueError, match=r"Clash: the port of blackboard key /camera/frame \(camera_frame\) has the "
                                         "name of a parameter"):
        key_ports(Clash)


@pytest.mark.parametrize(("key", "name"), [("/grasp/decision", "grasp_decision"), ("/my-line/3d", "my_line_3d"),
                                           ("/force/measured_n", "force_measured_n"), ("/3d/depth", "key_3d_depth")])
def test_entry_names_are_valid_btcpp_port_names(key, name):
    assert entry_name(key) == name


def test_only_decorators_btcpp_lacks_are_declared(xml_root):
    model = xml_root.find("TreeNodesModel")
    (deco,) = model.findall("Decorator")
    assert deco.get("ID") == "running_is_success"
    assert deco.find("description").text == "Report a running child as SUCCESS."
    assert model.findall("Control") == []


def test_a_tiny_recipe_without_description(write, registry):
    recipe = load_recipe(write("trees/t.yaml", "recipe: t\ntree: {scripted: {script: RS}}\n"), registry=registry)
    root = ET.fromstring(to_xml(recipe, registry))
    tree = root.find("BehaviorTree")
    assert "_description" not in tree.attrib
    (leaf,) = list(tree)
    assert leaf.attrib == {"ID": "scripted", "name": "scripted", "script": "RS"}
