"""YAML recipes -> validated `Recipe` -> py_trees tree: `load_recipe`, `build_tree`."""

from vfgrasp_bt.app.recipe.builder import build_tree
from vfgrasp_bt.app.recipe.loader import load_recipe, validate_file
from vfgrasp_bt.app.recipe.spec import NodeSpec, Recipe

__all__ = ["NodeSpec", "Recipe", "build_tree", "load_recipe", "validate_file"]
