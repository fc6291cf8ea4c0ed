"""Every shipped recipe's BehaviorTree.CPP export loads in BehaviorTree.CPP v4 itself (behaviortreepy,
its Python bindings), with a node model for each leaf type carrying the ports the export declares.

behaviortreepy registers Python leaves without ports, and BT.CPP refuses any attribute of a leaf
that its registration lacks, so the tree is loaded twice:

1. Structure: each leaf type registered as a simple action or condition (as the export's
   TreeNodesModel classes it), each custom decorator as a simple decorator, the leaves' port
   attributes left out. BT.CPP checks the XML, that every node type is known, the children count of
   every control node, decorator and leaf, and the ports of its built-in nodes (num_attempts, msec,
   success_count ...: known names, values that convert to their types).
2. Ports: each leaf type becomes a SubTree whose model (in <TreeNodesModel>) has the leaf's ports
   from the export's model, a parameter that is optional in the stage's declaration keeping a
   default. BT.CPP checks that every mandatory port (a required parameter) is given and takes each
   `{entry}` as a remapping to the parent's blackboard. BT.CPP does not check a SubTree's attributes
   against its model, so this test checks that every leaf attribute is a port of the model.
"""

from __future__ import annotations

import copy
import platform
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from behaviours.registry import default_registry
from vfgrasp_bt.app.recipe.btcpp import to_xml
from vfgrasp_bt.app.recipe.loader import validate_file
from vfgrasp_bt.app.recipe.paths import builtin_recipes, trees_root

if platform.system() != "Linux" or platform.machine() != "x86_64":
    pytest.skip("behaviortreepy ships wheels for Linux x86_64 only", allow_module_level=True)

import behaviortreepy as bt

LEAVES = ("Action", "Condition")


def shipped_recipes() -> list[Path]:
    return [p for p in builtin_recipes() if validate_file(p).kind == "recipe"]


def leaves(root: ET.Element) -> list[ET.Element]:
    tree = root.find("BehaviorTree")
    assert tree is not None
    return [el for el in tree.iter() if el.tag in LEAVES]


def load_structure(root: ET.Element) -> bt.Tree:
    root = copy.deepcopy(root)
    factory = bt.BehaviorTreeFactory()
    for el in root.find("TreeNodesModel"):
        register = {"Action": factory.register_simple_action, "Condition": factory.register_simple_condition,
                    "Decorator": factory.register_simple_decorator}[el.tag]
        register(el.get("ID"), (lambda status, node: status) if el.tag == "Decorator" else
                 (lambda node: bt.NodeStatus.SUCCESS))
    for leaf in leaves(root):
        for name in [k for k in leaf.attrib if k not in ("ID", "name")]:
            del leaf.attrib[name]
    return factory.create_tree_from_text(ET.tostring(root, encoding="unicode"))


def load_ports(root: ET.Element) -> bt.Tree:
    root = copy.deepcopy(root)
    registry = default_registry()
    factory = bt.BehaviorTreeFactory()
    model = root.find("TreeNodesModel")
    for el in model:
        if el.tag == "Decorator":
            factory.register_simple_decorator(el.get("ID"), lambda status, node: status)
            continue
        cls = registry.get(el.get("ID"))
        optional = {p.name for p in cls.params if not p.required}
        for port in el.findall("*"):
            if port.tag == "description":
                el.remove(port)
            elif port.get("name") in optional and "default" not in port.attrib:
                port.set("default", "unset")  # BT.CPP takes a port without a default as mandatory
        el.tag = "SubTree"
        body = ET.Element("BehaviorTree", {"ID": el.get("ID")})
        ET.SubElement(body, "AlwaysSuccess")
        root.insert(1, body)
    for leaf in leaves(root):
        leaf.tag = "SubTree"
    return factory.create_tree_from_text(ET.tostring(root, encoding="unicode"))


def test_every_shipped_recipe_is_checked():
    names = {str(p.relative_to(trees_root())) for p in shipped_recipes()}
    assert {"sausage.yaml", "adaptive.yaml", "stiffness_probe.yaml", "examples/06_retry_and_extends.yaml"} <= names


@pytest.mark.parametrize("path", shipped_recipes(), ids=lambda p: str(p.relative_to(trees_root())))
def test_btcpp_loads_the_export(path):
    recipe = validate_file(path).recipe
    root = ET.fromstring(to_xml(recipe))
    model = {el.get("ID"): {p.get("name") for p in el if p.tag.endswith("_port")}
             for el in root.find("TreeNodesModel") if el.tag in LEAVES}
    for leaf in leaves(root):
        assert set(leaf.attrib) - {"ID", "name"} <= model[leaf.get("ID")], leaf.get("name")
    tree = load_structure(root)
    assert tree.root_node().name() == root.find("BehaviorTree")[0].get("name")
    assert load_ports(root).root_node().name() == tree.root_node().name()


def test_btcpp_refuses_a_missing_required_port():
    """The port check can fail: `move` without its required `to`."""
    recipe = validate_file(trees_root() / "examples/02_sequence.yaml").recipe
    root = ET.fromstring(to_xml(recipe))
    move = next(el for el in leaves(root) if el.get("ID") == "move")
    del move.attrib["to"]
    with pytest.raises(RuntimeError, match=r"<Subtree ID=\"move\"> is defining a mandatory port called \[to\]"):
        load_ports(root)



def test_btcpp_refuses_an_unknown_built_in_port():
    """The structure check can fail: a retry with a misspelt attempts count."""
    recipe = validate_file(trees_root() / "sausage.yaml").recipe
    root = ET.fromstring(to_xml(recipe))
    retry = root.find(".//RetryUntilSuccessful")
    retry.set("num_attempt", retry.attrib.pop("num_attempts"))
    with pytest.raises(RuntimeError, match=r"a port with name \[num_attempt\] is found in the XML"):
        load_structure(root)
