"""What a product family file parses into (`drivers/sim/family.py` describes the file), and the
sizes and volumes its draws can take."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drivers.sim.catalogue import Placement

AXIS_SHAPES = ("cylinder", "capsule")
MAX_X_MM = 90.0
SIZE_RANGE_MM = (1.0, 300.0)
MAX_MASS_G = 2000.0
# HSV boxes must keep this far from the hand's range, so that the conversion to BGR and a
# texture's darker dots (rounded to whole grey levels) cannot land inside it.
HSV_MARGIN = (5, 12, 8)
SOFT_KEYS = ("poisson", "damping", "yield_strain")


@dataclass(frozen=True)
class Span:
    """A range values are drawn from (uniform, or log-uniform)."""

    low: float
    high: float
    log: bool = False

    def draw(self, rng: np.random.Generator) -> float:
        if self.log:
            return float(math.exp(rng.uniform(math.log(self.low), math.log(self.high))))
        return float(rng.uniform(self.low, self.high))


@dataclass(frozen=True)
class SizeRule:
    """One axis's size: a range in mm, or `ratio` times the size along axis `of`."""

    span: Span | None = None
    of: str | None = None
    ratio: Span = Span(1.0, 1.0)


@dataclass(frozen=True)
class ColourSource:
    """One colour of an item: picked from a BGR palette, or drawn in an OpenCV HSV box."""

    palette: tuple[tuple[int, int, int], ...] = ()
    hsv: tuple[Span, Span, Span] | None = None


@dataclass(frozen=True)
class TextureRange:
    dots: Span
    texels: Span
    contrast: Span


@dataclass(frozen=True)
class Properties:
    friction: Span
    max_pad_force_n: Span
    colors: tuple[ColourSource, ...]
    placement: Placement
    mass_g: Span | None = None
    density_g_cm3: Span | None = None
    young_pa: Span | None = None
    poisson: Span | None = None
    damping: Span | None = None
    yield_strain: Span | None = None
    max_strain: Span | None = None
    texture: TextureRange | None = None


@dataclass(frozen=True)
class Variant:
    label: str
    weight: float
    shapes: tuple[tuple[str, float], ...]
    axes: tuple[tuple[str, float], ...]
    sizes: tuple[tuple[str, SizeRule], ...]   # in the order they are drawn (aspect rules last)
    props: Properties


@dataclass(frozen=True)
class Family:
    name: str
    description: str
    variants: tuple[Variant, ...]
    sources: tuple[str, ...]
    path: str = ""



def size_bounds(sizes: tuple[tuple[str, SizeRule], ...]) -> dict[str, tuple[float, float]]:
    """The smallest and largest size each axis can be drawn with (mm)."""
    out: dict[str, tuple[float, float]] = {}
    for axis, rule in sizes:
        if rule.span is not None:
            out[axis] = (rule.span.low, rule.span.high)
        else:
            lo, hi = out[str(rule.of)]
            out[axis] = (lo * rule.ratio.low, hi * rule.ratio.high)
    return out


def own_frame(axis: str, size: tuple[float, float, float]) -> tuple[float, float, float]:
    x, y, z = size
    return {"z": (x, y, z), "x": (z, y, x), "y": (x, z, y)}[axis]


def envelope_volume_cm3(shape: str, axis: str, size_mm: tuple[float, float, float]) -> float:
    """The volume (cm^3) of the shape the simulated cell builds from these sizes."""
    sx, sy, sz = (v / 10.0 for v in own_frame(axis, size_mm))
    if shape == "box":
        return sx * sy * sz
    if shape in ("cylinder", "disc"):
        r = max(sx, sy) / 2
        return math.pi * r * r * sz
    if shape == "capsule":
        r = max(sx, sy) / 2
        return math.pi * r * r * max(sz - 2 * r, 0.0) + 4.0 / 3.0 * math.pi * r ** 3
    return math.pi / 6.0 * sx * sy * sz

