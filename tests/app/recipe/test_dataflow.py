"""The data-flow rule through sequence, selector, parallel and decorators (see dataflow's doc)."""

from __future__ import annotations

import pytest

from vfgrasp_bt.app.recipe.loader import load_recipe
from vfgrasp_bt.core.errors import RecipeError


def flow(write, reg, tree: str) -> list[str]:
    p = write("trees/r.yaml", "recipe: r\ntree:\n" + tree)
    try:
        load_recipe(p, registry=reg)
    except RecipeError as e:
        return [f"{x.node_path} {x.key}" for x in e.problems]
    return []


SEQ = "  sequence:\n    memory: {m}\n    children:\n"


def test_earlier_sibling_in_a_sequence_provides(write, reg):
    assert flow(write, reg, SEQ.format(m="true") + "      - capture: {}\n      - detect: {}\n") == []
    assert flow(write, reg, SEQ.format(m="false") + "      - capture: {}\n      - detect: {}\n") == []


def test_selector_provides_only_what_every_child_writes(write, reg):
    both = ("      - selector:\n          memory: true\n          children: [{capture: {}}, {capture: {}}]\n"
            "      - detect: {}\n")
    assert flow(write, reg, SEQ.format(m="true") + both) == []
    one = ("      - selector:\n          memory: true\n          children: [{capture: {}}, {scripted: {}}]\n"
           "      - detect: {}\n")
    assert flow(write, reg, SEQ.format(m="true") + one) == ["tree/sequence[1]/detect /scene/background"]


def test_later_selector_child_sees_what_earlier_failed_children_left(write, reg):
    # the second child runs only after the first failed: capture's writes are not guaranteed
    tree = "  selector:\n    memory: true\n    children: [{capture: {}}, {detect: {}}]\n"
    assert flow(write, reg, tree) == ["tree/selector[1]/detect /scene/background"]
    # ... unless the first fails only after writing: an inverter fails when its child succeeded
    tree = ("  selector:\n    memory: true\n    children:\n"
            "      - inverter: {child: {capture: {}}}\n      - detect: {}\n")
    assert flow(write, reg, tree) == []


def test_parallel_children_cannot_rely_on_each_other(write, reg):
    tree = "  parallel:\n    policy: success_on_all\n    children: [{capture: {}}, {detect: {}}]\n"
    assert flow(write, reg, tree) == ["tree/parallel[1]/detect /scene/background"]


@pytest.mark.parametrize("policy,problems", [("success_on_all", []),
                                             ("success_on_one", ["tree/sequence[1]/detect /scene/background"])])
def test_after_a_parallel_depends_on_its_policy(write, reg, policy, problems):
    tree = SEQ.format(m="true") + (f"      - parallel: {{policy: {policy}, children: [{{capture: {{}}}}, "
                                   "{scripted: {}}]}\n      - detect: {}\n")
    assert flow(write, reg, tree) == problems


@pytest.mark.parametrize("decorator,ok", [
    ("retry: {attempts: 2, ", True), ("repeat: {count: 2, ", True), ("timeout: {duration_s: 1, ", True),
    ("one_shot: {", True), ("running_is_failure: {", True),
    ("inverter: {", False), ("failure_is_success: {", False), ("running_is_success: {", False),
])
def test_decorators_map_their_childs_outcomes(write, reg, decorator, ok):
    tree = SEQ.format(m="true") + f"      - {decorator}child: {{capture: {{}}}}}}\n      - detect: {{}}\n"
    assert flow(write, reg, tree) == ([] if ok else ["tree/sequence[1]/detect /scene/background"])


def test_implicit_keys_are_always_there_and_requires_need_their_key(write, reg):
    tree = SEQ.format(m="true") + "      - capture: {}\n      - watch: {}\n"
    assert flow(write, reg, tree) == ["tree/sequence[1]/watch /contact"]
    tree = SEQ.format(m="true") + "      - capture: {}\n      - detect: {}\n      - watch: {}\n"
    assert flow(write, reg, tree) == []


def test_a_read_inside_an_include_is_checked_in_context(write, reg):
    write("trees/subtrees/d.yaml", "subtree: d\ntree: {detect: {}}\n")
    assert flow(write, reg, "  include: subtrees/d.yaml\n") == ["tree/d/detect /scene/background"]
    tree = SEQ.format(m="true") + "      - capture: {}\n      - include: subtrees/d.yaml\n"
    assert flow(write, reg, tree) == []
