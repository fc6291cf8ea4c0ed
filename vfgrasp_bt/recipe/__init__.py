"""YAML recipes -> validated `Recipe` -> py_trees tree: `load_recipe`, `build_tree`."""

from .builder import build_tree
from .loader import load_recipe, validate_file
from .spec import NodeSpec, Recipe

__all__ = ["NodeSpec", "Recipe", "build_tree", "load_recipe", "validate_file"]
