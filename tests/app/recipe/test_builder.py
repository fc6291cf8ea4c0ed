"""Built trees are py_trees composites and decorators named by node path, and tick as declared."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from drivers.mock import ManualClock
from vfgrasp_bt.app.recipe.builder import build_tree
from vfgrasp_bt.app.recipe.loader import load_recipe
from vfgrasp_bt.app.recipe.timeout import ClockTimeout
from vfgrasp_bt.core.errors import ParameterError, RecipeError


def build(write, reg, tree: str):
    r = load_recipe(write("trees/r.yaml", "recipe: r\ntree:\n" + tree), registry=reg)
    return build_tree(r, reg)


def nodes(root) -> dict[str, py_trees.behaviour.Behaviour]:
    return {n.name: n for n in root.iterate()}


def test_names_follow_node_paths_and_classes_are_py_trees(write, reg):
    root = build(write, reg, "  sequence:\n    memory: false\n    children:\n"
                             "      - selector: {memory: true, children: [{scripted: {}}]}\n"
                             "      - parallel: {policy: success_on_one, children: [{scripted: {}}]}\n"
                             "      - repeat: {count: 2, child: {scripted: {}}}\n")
    n = nodes(root)
    assert isinstance(n["sequence"], py_trees.composites.Sequence) and n["sequence"].memory is False
    assert isinstance(n["sequence[0]/selector"], py_trees.composites.Selector)
    assert isinstance(n["sequence[1]/parallel"].policy, py_trees.common.ParallelPolicy.SuccessOnOne)
    assert isinstance(n["sequence[2]/repeat"], py_trees.decorators.Repeat)
    assert "sequence[2]/repeat/scripted" in n


def test_retry_attempts_counts_every_run_including_the_first(write, reg):
    root = build(write, reg, "  retry: {attempts: 3, child: {scripted: {script: F}}}\n")
    child = root.children[0]
    statuses = []
    for _ in range(4):
        root.tick_once()
        statuses.append(root.status)
    assert statuses[:3] == [Status.RUNNING, Status.RUNNING, Status.FAILURE]
    assert child.starts == 3 + 1  # the fourth tick starts a fresh retry


def test_retry_stops_at_the_first_success(write, reg):
    root = build(write, reg, "  retry: {attempts: 3, child: {scripted: {script: RS}}}\n")
    root.tick_once()
    root.tick_once()
    assert root.status == Status.SUCCESS and root.children[0].starts == 1


def test_timeout_uses_the_cell_clock_not_wall_time(write, reg):
    root = build(write, reg, "  timeout: {duration_s: '1500 ms', child: {scripted: {script: R}}}\n")
    clock = ManualClock()
    for node in root.iterate():
        node.setup(clock=clock)
    root.tick_once()
    assert root.status == Status.RUNNING
    clock.advance(1.4)
    root.tick_once()
    assert root.status == Status.RUNNING
    clock.advance(0.1)
    root.tick_once()
    assert root.status == Status.FAILURE and root.feedback_message == "timed out after 1.5 s"
    assert root.children[0].status == Status.INVALID


def test_timeout_does_not_mask_a_success_on_the_last_tick():
    clock = ManualClock()
    child = py_trees.behaviours.StatusQueue("c", queue=[Status.RUNNING], eventually=Status.SUCCESS)
    t = ClockTimeout("t", child, 1.0)
    t.setup(clock=clock)
    t.tick_once()
    clock.advance(5.0)
    t.tick_once()
    assert t.status == Status.SUCCESS


def test_timeout_without_setup_says_so():
    t = ClockTimeout("t", py_trees.behaviours.Success("c"), 1.0)
    with pytest.raises(RuntimeError, match=r"t: setup\(cell=...\) was not called"):
        t.tick_once()


def test_one_shot_and_inverter_and_status_mappers(write, reg):
    root = build(write, reg, "  sequence:\n    memory: true\n    children:\n"
                             "      - one_shot: {child: {scripted: {script: S}}}\n"
                             "      - inverter: {child: {scripted: {script: F}}}\n"
                             "      - failure_is_success: {child: {scripted: {script: F}}}\n")
    root.tick_once()
    assert root.status == Status.SUCCESS
    one_shot_child = root.children[0].children[0]
    root.tick_once()
    assert one_shot_child.starts == 1  # not ticked again


def test_parallel_success_on_all_waits_for_every_child(write, reg):
    root = build(write, reg, "  parallel:\n    policy: success_on_all\n"
                             "    children: [{scripted: {script: S}}, {scripted: {script: RS}}]\n")
    root.tick_once()
    assert root.status == Status.RUNNING
    root.tick_once()
    assert root.status == Status.SUCCESS


def test_behaviour_init_errors_become_recipe_errors(write, reg):
    class Picky(reg.get("scripted")):
        """Refuse everything."""

        tag = "picky"

        def __init__(self, name=None, **params):
            raise ParameterError("script", "never happy")

    reg.add(Picky, "tests")
    r = load_recipe(write("trees/r.yaml", "recipe: r\ntree: {picky: {}}\n"), registry=reg)
    with pytest.raises(RecipeError, match=r"r.yaml:2:8 tree/picky: never happy"):
        build_tree(r, reg)
