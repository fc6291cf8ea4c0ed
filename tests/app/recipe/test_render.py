"""render: the dot graph carries the blackboard data flow and leaves the global blackboard alone."""

from __future__ import annotations

import py_trees

from vfgrasp_bt.app.recipe import render
from vfgrasp_bt.app.recipe.loader import load_recipe


def test_dot_graph_has_data_flow_edges_and_implicit_writers(write, reg):
    r = load_recipe(write("trees/r.yaml", "recipe: r\ntree:\n  sequence:\n    memory: true\n    children:\n"
                                          "      - capture: {}\n      - detect: {}\n"), registry=reg)
    keep = py_trees.blackboard.Client(name="outsider")
    keep.register_key(key="/outsider/key", access=py_trees.common.Access.WRITE)
    graph = render.dot_graph(r, reg)
    text = graph.to_string()
    assert '"/scene/background"' in text and '"/camera/frame"' in text
    assert '"/outsider/key"' not in text
    edges = {(e.get_source().strip('"'), e.get_destination().strip('"')) for e in graph.get_edges()}
    assert ("sequence[0]/capture", "/scene/background") in edges  # writes
    assert ("/scene/background", "sequence[1]/detect") in edges  # reads
    assert (render.IMPLICIT_CLIENT, "/camera/frame") in edges
    assert "/outsider/key" in py_trees.blackboard.Blackboard.keys()  # restored
