"""Package list for setuptools: `trees/` is shipped as the package `vfgrasp_bt.trees` (mapped in
pyproject.toml), which `packages.find` cannot discover because the folder sits outside vfgrasp_bt/."""

from setuptools import find_namespace_packages, setup

trees = ["vfgrasp_bt.trees", *(f"vfgrasp_bt.trees.{p}" for p in find_namespace_packages(where="trees"))]
code = find_namespace_packages(include=["vfgrasp_bt*", "behaviours*", "drivers*"])
setup(packages=[*code, *trees], package_dir={"vfgrasp_bt.trees": "trees"})
