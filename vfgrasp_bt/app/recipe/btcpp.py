"""Export a recipe's tree as BehaviorTree.CPP v4 XML, for viewing and editing in Groot2.

Control nodes map to their BT.CPP equivalents (memory sequence -> Sequence, reactive ->
ReactiveSequence, selector -> Fallback, retry -> RetryUntilSuccessful ...); decorators BT.CPP
lacks are custom `<Decorator ID=...>`. A stage becomes `<Action ID=tag>` or, when its class
declares `kind = "condition"`, `<Condition ID=tag>`, named by its short unique name (`short_names`).
Its parameters are input ports with their values; the blackboard keys it reads and writes are
input, output or inout ports remapped to a blackboard entry of the same name (`{grasp_decision}`
for `/grasp/decision`), so Groot2 draws the data flow. A complete `<TreeNodesModel>` declares
every leaf type and custom decorator used, with each port's type, default and description.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from typing import Any

from behaviours.base import VfBehaviour
from behaviours.registry import Registry, default_registry
from vfgrasp_bt.app.recipe.controls import CONTROLS
from vfgrasp_bt.app.recipe.render import short_names
from vfgrasp_bt.app.recipe.spec import NodeSpec, Recipe, plain
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.params import Param, type_name
from vfgrasp_bt.core.types import Pose

_TYPES = {float: "double", int: "int", bool: "bool", str: "std::string"}


def entry_name(key: str) -> str:
    """A blackboard key path as a BT.CPP port / entry name: `/grasp/decision` -> `grasp_decision`
    (letters, digits and '_', starting with a letter, as BT.CPP requires of port names)."""
    name = re.sub(r"[^A-Za-z0-9]+", "_", key).strip("_")
    return name if name[:1].isalpha() else f"key_{name}"


def _text(value: Any) -> str:
    v = plain(value)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, dict) and set(v) <= {"x_mm", "y_mm", "z_mm", "r_deg"}:
        return ";".join(repr(float(v[k])) for k in ("x_mm", "y_mm", "z_mm", "r_deg") if k in v)
    if isinstance(v, (dict, list)):
        return "json:" + json.dumps(v, separators=(",", ":"))
    return str(v)


def key_ports(cls: type[VfBehaviour]) -> list[tuple[str, str, str]]:
    """(direction, port name, key) for every key the stage reads or writes, in declaration order."""
    writes = set(cls.writes)
    reads = [*cls.reads, *(k for k in cls.optional_reads if k not in cls.reads)]
    out = [("inout_port" if k in writes else "input_port", entry_name(k), k) for k in reads]
    out += [("output_port", entry_name(k), k) for k in cls.writes if k not in reads]
    taken = {p.name for p in cls.params}
    clash = [f"{key} ({name})" for _, name, key in out if name in taken]
    if clash:
        raise ValueError(f"{cls.__name__}: the port of blackboard key {', '.join(clash)} has the name of a parameter; "
                         "BT.CPP needs unique port names")
    return out


def _param_type(p: Param) -> str:
    if p.type is Pose:
        return "Pose"
    return _TYPES.get(p.type, type_name(p.type))


def _leaf(spec: NodeSpec, name: str, cls: type[VfBehaviour], parent: ET.Element) -> None:
    el = ET.SubElement(parent, "Condition" if cls.kind == "condition" else "Action", {"ID": spec.tag, "name": name})
    for k, v in spec.params.items():
        if v is not None:  # an unset optional parameter: BT.CPP would read the text 'None'
            el.set(k, _text(v))
    for _, port, _key in key_ports(cls):
        el.set(port, f"{{{port}}}")


def _node(spec: NodeSpec, names: dict[str, str], reg: Registry, parent: ET.Element) -> None:
    name = names[spec.path]
    if spec.kind == "behaviour":
        cls = reg.get(spec.tag)
        if cls is None:
            raise ValueError(f"{spec.path}: behaviour '{spec.tag}' is not in the registry the recipe was loaded with")
        _leaf(spec, name, cls, parent)
        return
    p = spec.params
    attrs: dict[str, str] = {"name": name}
    tag = CONTROLS[spec.tag].btcpp
    if not tag:
        tag, attrs = "Decorator", {"ID": spec.tag, **attrs}
    if spec.tag in ("sequence", "selector") and not p["memory"]:
        tag = "ReactiveSequence" if spec.tag == "sequence" else "ReactiveFallback"
    elif spec.tag == "parallel":
        attrs["success_count"] = "-1" if p["policy"] == "success_on_all" else "1"
        attrs["failure_count"] = "1"
    elif spec.tag == "retry":
        attrs["num_attempts"] = str(p["attempts"])
    elif spec.tag == "timeout":
        attrs["msec"] = str(round(p["duration_s"] * 1000))
    elif spec.tag == "repeat":
        attrs["num_cycles"] = str(p["count"])
    elif spec.tag == "one_shot":
        attrs["then_skip"] = "false"
    el = ET.SubElement(parent, tag, attrs)
    for c in spec.children:
        _node(c, names, reg, el)


def _model(cls: type[VfBehaviour], parent: ET.Element) -> None:
    el = ET.SubElement(parent, "Condition" if cls.kind == "condition" else "Action", {"ID": cls.tag})
    for prm in cls.params:
        port = ET.SubElement(el, "input_port", {"name": prm.name, "type": _param_type(prm)})
        if not prm.required and prm.default is not None:
            port.set("default", _text(prm.default))
        unit = f" ({prm.unit})" if prm.unit and prm.unit != "1" else ""
        port.text = f"{prm.doc}{unit}"
    for direction, name, key in key_ports(cls):
        decl = K.SCHEMA.get(key)
        port = ET.SubElement(el, direction, {"name": name, "type": decl.type if decl else "", "default": f"{{{name}}}"})
        port.text = f"blackboard {key}: {decl.doc}" if decl else f"blackboard {key}"
    if cls.summary():
        ET.SubElement(el, "description").text = cls.summary()


def to_xml(recipe: Recipe, registry: Registry | None = None) -> str:
    reg = registry if registry is not None else default_registry()
    root = ET.Element("root", {"BTCPP_format": "4", "main_tree_to_execute": recipe.name})
    tree = ET.SubElement(root, "BehaviorTree", {"ID": recipe.name})
    if recipe.description:
        tree.set("_description", recipe.description)
    _node(recipe.tree, short_names(recipe.tree), reg, tree)
    model = ET.SubElement(root, "TreeNodesModel")
    seen: set[str] = set()
    for n in recipe.nodes():
        if n.tag in seen:
            continue
        seen.add(n.tag)
        cls = reg.get(n.tag) if n.kind == "behaviour" else None
        if cls is not None:
            _model(cls, model)
        elif n.kind == "decorator" and not CONTROLS[n.tag].btcpp:
            ET.SubElement(ET.SubElement(model, "Decorator", {"ID": n.tag}), "description").text = CONTROLS[n.tag].doc
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"
