"""vfgrasp-bt: behaviour-tree grasp cells for food, with visual feedback and force servoing."""

__version__ = "0.1.0"
