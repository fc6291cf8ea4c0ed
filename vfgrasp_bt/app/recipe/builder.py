"""Build the py_trees tree of a validated recipe (the recipe's tree only: the runner puts the
implicit sense / perceive children in front). Node names are the node paths without 'tree/', so
run records and renders name nodes the way validation messages do.
"""

from __future__ import annotations

from py_trees.behaviour import Behaviour

from behaviours.registry import Registry, default_registry
from vfgrasp_bt.app.recipe.controls import CONTROLS
from vfgrasp_bt.app.recipe.spec import NodeSpec, Recipe
from vfgrasp_bt.core.errors import ParameterError, Problem, RecipeError


def build_node(spec: NodeSpec, registry: Registry) -> Behaviour:
    children = [build_node(c, registry) for c in spec.children]
    if spec.kind == "behaviour":
        cls = registry.get(spec.tag)
        if cls is None:
            raise RecipeError(Problem(spec.location, f"unknown behaviour '{spec.tag}'", spec.path, spec.tag))
        try:
            return cls(name=spec.name, **spec.params)
        except ParameterError as e:  # cross-parameter checks a behaviour makes in __init__
            raise RecipeError(Problem(spec.location, e.message, spec.path, e.key)) from None
    return CONTROLS[spec.tag].build(spec.name, spec.params, children)


def build_tree(recipe: Recipe | NodeSpec, registry: Registry | None = None) -> Behaviour:
    """The py_trees root for a loaded recipe (or one of its nodes)."""
    reg = registry if registry is not None else default_registry()
    spec = recipe.tree if isinstance(recipe, Recipe) else recipe
    return build_node(spec, reg)
