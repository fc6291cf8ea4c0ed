"""render: the dot graph carries the blackboard data flow, labels nodes with short names in plain
text, ranks keys under their writers and leaves the global blackboard alone."""

from __future__ import annotations

import py_trees

from vfgrasp_bt.app.recipe import render
from vfgrasp_bt.app.recipe.loader import load_recipe

RECIPE = """\
recipe: r
tree:
  sequence:
    memory: true
    children:
      - capture: {}
      - retry: {attempts: 2, child: {detect: {}}}
      - parallel: {policy: success_on_one, children: [{detect: {}}, {grip: {name: hold}}]}
"""


def edges(graph) -> set[tuple[str, str]]:
    return {(e.get_source().strip('"'), e.get_destination().strip('"')) for e in graph.get_edges()}


def labels(graph) -> dict[str, str]:
    nodes = [n for g in (graph, *graph.get_subgraphs()) for n in g.get_nodes()]
    return {n.get_name().strip('"'): str(n.get("label")).strip('"') for n in nodes if n.get("label")}


def test_dot_graph_has_data_flow_edges_and_leaves_the_blackboard_alone(write, reg):
    r = load_recipe(write("trees/r.yaml", RECIPE), registry=reg)
    keep = py_trees.blackboard.Client(name="outsider")
    keep.register_key(key="/outsider/key", access=py_trees.common.Access.WRITE)
    graph = render.dot_graph(r, reg)
    text = graph.to_string()
    assert '"/scene/background"' in text and '"/outsider/key"' not in text
    assert ("sequence[0]/capture", "/scene/background") in edges(graph)  # writes
    assert ("/scene/background", "sequence[1]/retry/detect") in edges(graph)  # reads
    assert "/outsider/key" in py_trees.blackboard.Blackboard.keys()  # restored


def test_the_keys_sense_and_perceive_provide_are_left_out_unless_asked_for(write, reg):
    r = load_recipe(write("trees/r.yaml", RECIPE), registry=reg)
    assert '"/camera/frame"' not in render.dot_graph(r, reg).to_string()
    graph = render.dot_graph(r, reg, implicit=True)
    assert (render.IMPLICIT_CLIENT, "/camera/frame") in edges(graph)


def test_nodes_carry_short_names_and_plain_text_flags(write, reg):
    r = load_recipe(write("trees/r.yaml", RECIPE), registry=reg)
    got = labels(render.dot_graph(r, reg))
    assert got["sequence"] == "sequence\nmemory"  # no circled M: the default fonts lack the glyph
    assert got["sequence[1]/retry"] == "retry\n2 attempts"
    assert got["sequence[1]/retry/detect"] == "detect"
    assert got["sequence[2]/parallel[0]/detect"] == "detect_2"
    assert got["sequence[2]/parallel"] == "parallel\nsuccess on one"
    assert got["sequence[2]/parallel[1]/hold"] == "hold\n(grip)"
    assert got["/scene/background"] == "/scene/background"  # the key alone, not 'key: -'
    assert all("\u24c2" not in label for label in got.values())


def test_writes_rank_keys_below_their_writers_reads_do_not(write, reg):
    graph = render.dot_graph(load_recipe(write("trees/r.yaml", RECIPE), registry=reg), reg)
    for e in graph.get_edges():
        if e.get("color") == "blue":
            assert e.get("constraint") is None
        elif e.get("color") == "green":
            assert e.get("constraint") in (False, "false", "False")
    assert all(sub.get("rank") is None for sub in graph.get_subgraphs())


def test_short_names_label_subtree_tag_and_number_repeats(write, reg):
    write("trees/subtrees/prep.yaml", "subtree: prep\ntree: {sequence: {memory: true, children: [{detect: {}}]}}\n")
    r = load_recipe(write("trees/s.yaml", "recipe: s\ntree:\n  sequence:\n    memory: true\n    children:\n"
                                          "      - sequence: {memory: false, name: detect, children: [{capture: {}}]}\n"
                                          "      - include: subtrees/prep.yaml\n      - detect: {}\n"),
                    registry=reg)
    assert list(render.short_names(r.tree).values()) == ["sequence", "detect", "capture", "prep", "detect_2",
                                                         "detect_3"]
