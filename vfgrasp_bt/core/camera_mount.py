"""Where the eye-in-hand camera sits on the hand: the cell config's `camera_in_hand` section.

The hand frame is the arm's tool frame: origin at the TCP (midway between the fingertip pads),
x along the fingers' closing axis (the left finger at -x), y across the fingers, z up towards the
palm. The camera is given by its optical centre and the hand-frame point it is aimed at; its
image x runs along the hand's +x (the left finger on the image's left), which is how both the
simulated and the lab mount hold it. Behaviours use it to turn an image point and its depth into
millimetres in the hand frame (e.g. to re-centre the fingers on an object across the pads).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from vfgrasp_bt.core.types import Intrinsics

CONFIG_KEY = "camera_in_hand"


@dataclass(frozen=True)
class CameraInHand:
    """An eye-in-hand camera: optical centre and aim point in the hand frame (mm)."""

    position_mm: tuple[float, float, float]
    look_at_mm: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def rotation(self) -> np.ndarray:
        """3x3 matrix whose columns are the camera's OpenCV axes (x right, y down, z forward) in
        the hand frame."""
        forward = np.subtract(self.look_at_mm, self.position_mm).astype(float)
        forward /= np.linalg.norm(forward)
        right = np.array([1.0, 0.0, 0.0])
        right -= forward * float(forward @ right)  # orthogonal to the optical axis
        right /= np.linalg.norm(right)
        down = np.cross(forward, right)
        return np.column_stack([right, down, forward])

    def to_hand_mm(self, points_camera_m: np.ndarray) -> np.ndarray:
        """Camera-frame points (N, 3) in metres -> hand-frame points (N, 3) in millimetres."""
        p = np.asarray(points_camera_m, dtype=float).reshape(-1, 3) * 1000.0
        return p @ self.rotation().T + np.asarray(self.position_mm, dtype=float)

    def pixels_to_hand_mm(self, intrinsics: Intrinsics, uv: np.ndarray, z_m: np.ndarray) -> np.ndarray:
        """Pixels (N, 2) with their depths (N,) along the optical axis -> hand-frame points (N, 3) mm."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        z = np.asarray(z_m, dtype=float).reshape(-1)
        cam = np.column_stack([(uv[:, 0] - intrinsics.ppx) * z / intrinsics.fx,
                               (uv[:, 1] - intrinsics.ppy) * z / intrinsics.fy, z])
        return self.to_hand_mm(cam)

    def as_config(self) -> dict[str, list[float]]:
        return {"position_mm": list(self.position_mm), "look_at_mm": list(self.look_at_mm)}


def _vector(value: Any) -> tuple[float, float, float] | None:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        return None
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value):
        return None
    return float(value[0]), float(value[1]), float(value[2])


def parse_camera_in_hand(value: Any) -> tuple[CameraInHand | None, str | None]:
    """(the mount, None) from a config mapping {position_mm: [x, y, z], look_at_mm: [x, y, z]};
    (None, why) when it is malformed."""
    if not isinstance(value, Mapping):
        return None, f"{CONFIG_KEY} must be a mapping {{position_mm: [x, y, z], look_at_mm: [x, y, z]}}"
    unknown = sorted(set(value) - {"position_mm", "look_at_mm"})
    if unknown:
        return None, f"{CONFIG_KEY}: unknown key(s) {', '.join(unknown)} (known: position_mm, look_at_mm)"
    position = _vector(value.get("position_mm"))
    look_at = _vector(value.get("look_at_mm", [0.0, 0.0, 0.0]))
    if position is None or look_at is None:
        return None, f"{CONFIG_KEY}: position_mm and look_at_mm must be [x, y, z] in mm"
    axis = np.subtract(look_at, position)
    if np.linalg.norm(axis) < 1.0 or np.linalg.norm(axis[1:]) < 1e-6:
        return None, (f"{CONFIG_KEY}: the camera must look at a point at least 1 mm away and not along "
                      f"the hand's x axis (its image x runs along hand x)")
    return CameraInHand(position, look_at), None


def camera_in_hand_of(config: Mapping[str, Any]) -> CameraInHand | None:
    """The mount a cell's (already validated) config declares, or None when it has none."""
    value = config.get(CONFIG_KEY)
    if value is None:
        return None
    mount, _ = parse_camera_in_hand(value)
    return mount
