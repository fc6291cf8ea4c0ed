"""Export a recipe's tree as BehaviorTree.CPP v4 XML, for viewing in Groot2.

Control nodes map to their BT.CPP equivalents (memory sequence -> Sequence, reactive ->
ReactiveSequence, selector -> Fallback, retry -> RetryUntilSuccessful ...); behaviours become
nodes named by their tag with their parameters as attributes, and a TreeNodesModel declares
every behaviour's parameters as input ports (with defaults and docs) so Groot2 can show them.
Decorators BT.CPP lacks are declared as custom decorators.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from typing import Any

from behaviours.registry import Registry, default_registry
from vfgrasp_bt.app.recipe.controls import CONTROLS
from vfgrasp_bt.app.recipe.spec import NodeSpec, Recipe, plain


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


def _node(spec: NodeSpec, parent: ET.Element) -> None:
    attrs: dict[str, str] = {"name": spec.name}
    if spec.kind == "behaviour":
        el = ET.SubElement(parent, spec.tag, attrs)
        for k, v in spec.params.items():
            if v is not None:  # an unset optional parameter: BT.CPP would read the text 'None'
                el.set(k, _text(v))
        return
    p = spec.params
    tag = CONTROLS[spec.tag].btcpp or spec.tag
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
        _node(c, el)


def to_xml(recipe: Recipe, registry: Registry | None = None) -> str:
    reg = registry if registry is not None else default_registry()
    root = ET.Element("root", {"BTCPP_format": "4", "main_tree_to_execute": recipe.name})
    tree = ET.SubElement(root, "BehaviorTree", {"ID": recipe.name})
    if recipe.description:
        tree.set("_description", recipe.description)
    _node(recipe.tree, tree)
    model = ET.SubElement(root, "TreeNodesModel")
    seen: set[str] = set()
    for n in recipe.nodes():
        if n.tag in seen:
            continue
        seen.add(n.tag)
        if n.kind == "behaviour" and reg.get(n.tag) is not None:
            cls = reg.get(n.tag)
            assert cls is not None
            el = ET.SubElement(model, "Action", {"ID": n.tag})
            for prm in cls.params:
                port = ET.SubElement(el, "input_port", {"name": prm.name})
                if not prm.required and prm.default is not None:
                    port.set("default", _text(prm.default))
                unit = f" ({prm.unit})" if prm.unit and prm.unit != "1" else ""
                port.text = f"{prm.doc}{unit}"
        elif n.kind == "decorator" and not CONTROLS[n.tag].btcpp:
            ET.SubElement(model, "Decorator", {"ID": n.tag})
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"
