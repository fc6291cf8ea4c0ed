"""Shared values passed between drivers, perception and behaviours. Units are in the names."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

FINGERS: tuple[str, str] = ("left", "right")


class PerFinger(Mapping[str, float]):
    """One number per finger (a force in N, a closure, an offset: the key that holds it says which),
    read like a mapping (`v["left"]`, `v.get(f, 0.0)`) and immutable, so a stage cannot change
    another stage's value in place. It equals any mapping with the same items."""

    __slots__ = ("_values",)

    def __init__(self, values: Mapping[str, float] | None = None, /, **by_finger: float):
        self._values = {str(f): float(v) for f, v in {**(values or {}), **by_finger}.items()}

    def __getitem__(self, finger: str) -> float:
        return self._values[finger]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f"PerFinger({self._values!r})"


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics in pixels (OpenCV / librealsense convention, x right, y down)."""

    width: int
    height: int
    fx: float
    fy: float
    ppx: float
    ppy: float
    coeffs: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)

    def camera_matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.ppx], [0.0, self.fy, self.ppy], [0.0, 0.0, 1.0]])

    def deproject(self, u: float, v: float, z_m: float) -> tuple[float, float, float]:
        """Pixel (u, v) at depth z (m, along the optical axis) -> camera-frame point in metres."""
        return ((u - self.ppx) * z_m / self.fx, (v - self.ppy) * z_m / self.fy, z_m)

    def project(self, x_m: float, y_m: float, z_m: float) -> tuple[float, float]:
        return (self.fx * x_m / z_m + self.ppx, self.fy * y_m / z_m + self.ppy)


@dataclass(frozen=True, eq=False)
class Frame:
    """One RGB-D frame: colour (H, W, 3) uint8 BGR, depth (H, W) uint16 in depth units.

    `depth_scale_m` is metres per depth unit (the D405 default is 1e-4; always read it from the
    device). A depth of 0 means no measurement.
    """

    color_bgr: np.ndarray
    depth: np.ndarray
    depth_scale_m: float
    intrinsics: Intrinsics
    timestamp_s: float
    index: int

    def depth_m(self) -> np.ndarray:
        """Depth in metres as float32, 0 where there is no measurement."""
        return self.depth.astype(np.float32) * np.float32(self.depth_scale_m)

    @property
    def shape(self) -> tuple[int, int]:
        return self.color_bgr.shape[:2]


@dataclass(frozen=True)
class Pose:
    """A four-axis (MG400-like) tool pose: position in mm, rotation about z in degrees."""

    x_mm: float
    y_mm: float
    z_mm: float
    r_deg: float = 0.0

    def as_tuple(self) -> tuple[float, float, float, float]:
        return (self.x_mm, self.y_mm, self.z_mm, self.r_deg)

    def __str__(self) -> str:
        """For messages: to 0.1 mm / 0.1 deg (repr keeps every digit)."""
        return (f"Pose(x_mm={round(self.x_mm, 1)}, y_mm={round(self.y_mm, 1)}, z_mm={round(self.z_mm, 1)}, "
                f"r_deg={round(self.r_deg, 1)})")

    def distance_mm(self, other: Pose) -> float:
        return float(np.hypot(np.hypot(self.x_mm - other.x_mm, self.y_mm - other.y_mm),
                              self.z_mm - other.z_mm))

    def offset(self, dx_mm: float = 0.0, dy_mm: float = 0.0, dz_mm: float = 0.0,
               dr_deg: float = 0.0) -> Pose:
        return Pose(self.x_mm + dx_mm, self.y_mm + dy_mm, self.z_mm + dz_mm, self.r_deg + dr_deg)


@dataclass(frozen=True)
class FingerState:
    """One finger: closure in [0, 1] (0 open), motor current in mA, whether it still moves."""

    closure: float
    current_ma: float = 0.0
    moving: bool = False
    error: str | None = None
    temperature_c: float | None = None


@dataclass(frozen=True)
class HandState:
    fingers: Mapping[str, FingerState]
    timestamp_s: float = 0.0

    def closure(self, finger: str) -> float:
        return self.fingers[finger].closure

    @property
    def error(self) -> str | None:
        errs = [f"{n}: {f.error}" for n, f in self.fingers.items() if f.error]
        return "; ".join(errs) or None


class ArmMode(StrEnum):
    DISABLED = "disabled"
    IDLE = "idle"
    MOVING = "moving"
    ERROR = "error"


@dataclass(frozen=True)
class ArmState:
    pose: Pose
    mode: ArmMode = ArmMode.IDLE
    error: str | None = None
    timestamp_s: float = 0.0


@dataclass(frozen=True)
class Outcome:
    """What a finished behaviour reports into the run summary."""

    stage: str
    status: str
    reason: str = ""
    values: Mapping[str, object] = field(default_factory=dict)


@dataclass(frozen=True)
class HandAppearance:
    """The hand's known colour (the method assumes it is known beforehand).

    The simulated hand and synthetic scenes are painted `color_bgr`; perception finds the hand by
    the HSV range (OpenCV convention: H in 0..179, S and V in 0..255). Blue is rare in food.
    """

    color_bgr: tuple[int, int, int] = (200, 70, 20)
    hsv_low: tuple[int, int, int] = (95, 120, 50)
    hsv_high: tuple[int, int, int] = (130, 255, 255)


HAND_APPEARANCE = HandAppearance()
