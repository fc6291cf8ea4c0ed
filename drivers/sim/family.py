"""Product families: ranges from which `vfgrasp sim generate` draws catalogue objects.

A family file (`drivers/sim/families/<name>.yaml`) describes a kind of product a food line handles,
so that the cell can be judged on items nobody tuned on. Schema (`?` = optional):

```yaml
name: rigid_cups                     # must equal the file's stem
description: Yoghurt cups, dessert pots, sealed tubs.
variants:                            # weighted kinds; each may override any range below
  - label: yoghurt cup
    weight: 3
    shape: cylinder                  # a name, or weights {cylinder: 2, box: 1}
    axis?: z                         # cylinder / capsule axis: a name or weights {y: 3, x: 1}
    size_mm: {x: [55, 80], y: {of: x}, z: [50, 95]}   # per axis: a range, or {of: AXIS, ratio?: RANGE}
density_g_cm3: [0.5, 1.0]            # or mass_g: RANGE (thin_shell needs mass_g)
young_pa: rigid                      # or RANGE, drawn log-uniform
poisson?: [0.3, 0.45]                # soft only, like damping? (s) and yield_strain?
friction: [0.25, 0.45]
damage: {max_pad_force_n: [40, 80], max_strain?: [0.2, 0.3]}
appearance:
  colors:                            # one entry per colour of an item (1 to 4)
    - palette: [[235, 235, 235], [60, 60, 200]]    # BGR colours, one picked
    - hsv: {h: [0, 30], s: [80, 200], v: [120, 230]}   # OpenCV HSV (H 0..179), clear of the hand
  texture: {dots: [0.06, 0.12], texels: 32, contrast: [0.15, 0.3]}   # or none
placement: {x_mm: [-4, 4], y_mm: [-4, 4], yaw_deg: [-20, 20]}     # copied to every item
sources: ["where the ranges come from, in plain words"]
```

A RANGE is [low, high] or one number. Every range is checked against the catalogue's own limits
(`drivers/sim/catalogue.py`), so every draw is a valid object; `generate` parses each item with
`parse_object` all the same (`drivers/sim/generate.py`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from drivers.sim.catalogue import AXES, load_each, load_named, read_yaml, yaml_names
from drivers.sim.family_parse import parse_family
from drivers.sim.family_types import AXIS_SHAPES, Family, Span, envelope_volume_cm3, size_bounds

__all__ = ["FAMILIES_DIR", "Family", "describe", "envelope_volume_cm3", "family_names", "load_families", "load_family",
           "load_family_file", "parse_family", "size_bounds"]

FAMILIES_DIR = Path(__file__).parent / "families"


def family_names(directory: Path = FAMILIES_DIR) -> list[str]:
    return yaml_names(directory)


def load_family_file(path: str | Path) -> Family:
    return parse_family(read_yaml(path), str(path))


def load_family(name: str, directory: Path = FAMILIES_DIR) -> Family:
    """A family by name ('rigid_cups') or a path to a family YAML file."""
    return load_named(name, directory, load_family_file, "product family", "families")


def load_families(directory: Path = FAMILIES_DIR) -> list[Family]:
    """Every family, all files checked; problems of all files are raised together."""
    return load_each((directory / f"{name}.yaml" for name in family_names(directory)), load_family_file)



def describe(family: Family) -> dict[str, Any]:
    """What a family spans, for `vfgrasp sim families`: shapes, sizes, mass, modulus, friction, force."""
    shapes = sorted({s for v in family.variants for s, _ in v.shapes})
    lows = {a: min(size_bounds(v.sizes)[a][0] for v in family.variants) for a in AXES}
    highs = {a: max(size_bounds(v.sizes)[a][1] for v in family.variants) for a in AXES}
    youngs = [v.props.young_pa for v in family.variants if v.props.young_pa is not None]
    rigid = any(v.props.young_pa is None for v in family.variants)

    def extent(spans: list[Span]) -> list[float] | None:
        return [min(s.low for s in spans), max(s.high for s in spans)] if spans else None

    masses = []
    for v in family.variants:
        b = size_bounds(v.sizes)
        if v.props.mass_g is not None:
            masses.append(v.props.mass_g)
        else:
            d = v.props.density_g_cm3
            vols = [envelope_volume_cm3(s, a if s in AXIS_SHAPES else "z", tuple(b[x][i] for x in AXES))  # type: ignore[arg-type]
                    for s, _ in v.shapes for a, _ in v.axes for i in (0, 1)]
            masses.append(Span(min(vols) * d.low, max(vols) * d.high))  # type: ignore[union-attr]
    return {"name": family.name, "description": family.description,
            "variants": [v.label for v in family.variants], "shapes": shapes,
            "size_mm": {a: [lows[a], highs[a]] for a in AXES}, "mass_g": extent(masses),
            "young_pa": extent(youngs), "rigid": rigid,
            "friction": extent([v.props.friction for v in family.variants]),
            "max_pad_force_n": extent([v.props.max_pad_force_n for v in family.variants]),
            "sources": list(family.sources)}

