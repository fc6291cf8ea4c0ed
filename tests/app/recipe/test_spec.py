"""spec: the resolved recipe loads again to the same tree (run folders can be replayed)."""

from __future__ import annotations

from vfgrasp_bt.app.recipe.loader import load_recipe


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


def test_every_built_in_recipe_round_trips(tmp_path):
    """The shipped recipes (a parallel with success_on_one in adaptive.yaml) load again from their
    resolved form: what `vfgrasp replay` reads from a run folder."""
    from vfgrasp_bt.app.recipe.paths import trees_root

    root = trees_root()
    recipes = sorted(p for p in root.glob("*.yaml"))
    assert any(p.name == "adaptive.yaml" for p in recipes)
    for path in recipes:
        r = load_recipe(path)
        out = tmp_path / path.name
        out.write_text(r.resolved_yaml())
        again = load_recipe(out)
        assert again.resolved() == r.resolved(), path.name
