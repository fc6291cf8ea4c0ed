"""spec: the resolved recipe loads again to the same tree (run folders can be replayed)."""

from __future__ import annotations

from vfgrasp_bt.recipe.loader import load_recipe


def test_resolved_yaml_round_trips(write, reg, tmp_path):
    write("trees/subtrees/s.yaml", "subtree: s\nparams: {sp: 0.3}\ntree: {grip: {speed: $sp, mode: firm}}\n")
    p = write("trees/r.yaml", "recipe: r\nlimits: {max_closure: 0.8}\nparams: {spot: {x_mm: 1, y_mm: 2, z_mm: 3}}\n"
                              "tree:\n  sequence:\n    memory: true\n    children:\n"
                              "      - go: {to: $spot}\n      - include: subtrees/s.yaml\n"
                              "      - scripted: {script: '$$S'}\n")
    r = load_recipe(p, registry=reg)
    text = r.resolved_yaml()
    assert text.startswith(f"# resolved from {p} (sha256 {r.sha256})\n")
    again = load_recipe(write("resolved/r.yaml", text), registry=reg)
    assert again.resolved() == r.resolved()
    assert again.limits == r.limits
    assert [n.params for n in again.nodes()] == [n.params for n in r.nodes()]
