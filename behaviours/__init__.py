"""The grasp stages, one py_trees behaviour per module, named after its recipe tag."""
