"""What a run log says about where it came from: its metadata record (recipe and its sha256,
cell, object, seed, the simulated cell's randomisation draws, package versions, the git commit
when the package runs from a checkout) and its attachments (the resolved recipe, the cell file)."""

from __future__ import annotations

import functools
import json
import subprocess
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.record import to_jsonable

PACKAGES = ("vfgrasp-bt", "py-trees", "numpy", "opencv-python-headless", "mujoco", "mcap", "foxglove-sdk")


def package_versions() -> dict[str, str]:
    out = {}
    for name in PACKAGES:
        try:
            out[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            continue
    return out


@functools.cache
def git_commit() -> str | None:
    """The commit of the checkout this package runs from (with `+dirty` when files differ), or None
    for an installed copy."""
    root = Path(__file__).resolve().parents[2]
    if not (root / ".git").exists():
        return None
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return f"{head}{'+dirty' if dirty else ''}" if head else None


def run_metadata(info: dict[str, Any], cell: Any, resolved_yaml: str) -> tuple[dict[str, str],
                                                                                list[tuple[str, str, bytes]]]:
    """The metadata record (every value a string; structures as JSON) and the attachments."""
    config = dict(cell.config or {})
    # the draws only: asking the simulated cell for its whole ground truth here would do work
    randomised = getattr(cell.truth, "randomised", None)
    meta = {
        "recipe": str(info.get("recipe", "")),
        "recipe_path": str(info.get("recipe_path", "")),
        "recipe_sha256": str(info.get("recipe_sha256", "")),
        "cell": str(cell.name),
        "cell_file": str(config.get("_path", "")),
        "object": json.dumps(to_jsonable(config.get("object") or info.get("object") or "")),
        "seed": json.dumps(to_jsonable(config.get("seed"))),
        "randomised": json.dumps(to_jsonable(randomised)),
        "packages": json.dumps(package_versions()),
        "git_commit": git_commit() or "",
    }
    attachments = []
    if resolved_yaml:
        attachments.append(("recipe.resolved.yaml", "application/yaml", resolved_yaml.encode()))
    cell_file = config.get("_path")
    if cell_file and Path(str(cell_file)).is_file():
        attachments.append((Path(str(cell_file)).name, "application/yaml", Path(str(cell_file)).read_bytes()))
    return meta, attachments
