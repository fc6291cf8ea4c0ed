"""`generate`: catalogue objects drawn from a product family (`drivers/sim/family.py`).

Item k of `generate(family, count, seed)` comes from its own random stream (the family's name, the
seed and k), so it depends on nothing else: a larger count extends a smaller one, and the same
command writes the same bytes. Every item is parsed by the catalogue's `parse_object`.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from drivers.sim import family_types as ranges
from drivers.sim.catalogue import ObjectSpec, dot_color, in_hand_range, parse_object
from drivers.sim.family_types import ColourSource, Family, Variant
from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import ObjectFileError

COLOUR_TRIES = 32
FAMILY_TAG = 0xFA417


@dataclass(frozen=True)
class GeneratedItem:
    """One drawn object: its catalogue name, its YAML text and the parsed spec."""

    name: str
    text: str
    spec: ObjectSpec


def _sig(value: float, digits: int = 3) -> float:
    """`value` to `digits` significant digits: short, readable numbers in the written files."""
    return float(f"{value:.{digits}g}")


def _choose(rng: np.random.Generator, weighted: tuple[tuple[Any, float], ...]) -> Any:
    total = sum(w for _, w in weighted)
    u = rng.uniform(0.0, total)
    for item, w in weighted:
        if u < w:
            return item
        u -= w
    return weighted[-1][0]


def _hsv_to_bgr(h: int, s: int, v: int) -> tuple[int, int, int]:
    import cv2

    b, g, r = cv2.cvtColor(np.array([[[h, s, v]]], dtype=np.uint8), cv2.COLOR_HSV2BGR)[0, 0]
    return int(b), int(g), int(r)


def _draw_colour(rng: np.random.Generator, src: ColourSource, contrast: float | None, where: str
                 ) -> tuple[int, int, int]:
    """A colour clear of the hand's range, texture dots included (redrawn, within COLOUR_TRIES)."""
    for _ in range(COLOUR_TRIES):
        if src.hsv is not None:
            h, s, v = (int(rng.integers(int(sp.low), int(sp.high) + 1)) for sp in src.hsv)
            col = _hsv_to_bgr(h, s, v)
        else:
            col = src.palette[int(rng.integers(len(src.palette)))]
        shades = [col] + ([dot_color(col, contrast)] if contrast is not None else [])
        if not any(in_hand_range(c) for c in shades):
            return col
    raise ObjectFileError.at(where, f"no colour clear of the hand's range in {COLOUR_TRIES} draws")


def draw_object(family: Family, seed: int, k: int) -> dict[str, Any]:
    """Item k of the family for this seed, as the mapping an object file holds."""
    rng = np.random.default_rng([FAMILY_TAG, zlib.crc32(family.name.encode()), seed, k])
    v: Variant = _choose(rng, tuple((var, var.weight) for var in family.variants))
    p = v.props
    shape = str(_choose(rng, v.shapes))
    axis = str(_choose(rng, v.axes))
    size: dict[str, float] = {}
    for ax, rule in v.sizes:
        raw = rule.span.draw(rng) if rule.span is not None else size[str(rule.of)] * rule.ratio.draw(rng)
        low, high = ranges.SIZE_RANGE_MM
        size[ax] = min(max(_sig(raw), low), ranges.MAX_X_MM if ax == "x" else high)
    dims = (size["x"], size["y"], size["z"])
    use_axis = shape in ranges.AXIS_SHAPES and axis != "z"
    if p.mass_g is not None:
        mass = p.mass_g.draw(rng)
    else:
        mass = p.density_g_cm3.draw(rng) * ranges.envelope_volume_cm3(shape, axis if use_axis else "z", dims)  # type: ignore[union-attr]
    obj: dict[str, Any] = {"name": f"{family.name}_s{seed}_{k}",
                           "description": f"{v.label} ({family.name} family, seed {seed}, item {k})",
                           "shape": shape}
    if use_axis:
        obj["axis"] = axis
    obj["size_mm"] = list(dims)
    obj["mass_g"] = min(max(_sig(mass), 0.1), ranges.MAX_MASS_G)
    tex = p.texture
    texture = None
    if tex is not None:
        texture = {"dots": min(max(_sig(tex.dots.draw(rng), 2), 0.01), 0.5),
                   "texels": round(tex.texels.draw(rng)),
                   "contrast": min(max(_sig(tex.contrast.draw(rng), 2), 0.01), 0.9)}
    contrast = texture["contrast"] if texture else None
    colours = [list(_draw_colour(rng, src, contrast, family.path)) for src in p.colors]
    obj["appearance"] = {"colors_bgr": colours, "texture": texture if texture else "none"}
    if p.young_pa is not None:
        obj["young_pa"] = _sig(p.young_pa.draw(rng))
        for key in ranges.SOFT_KEYS:
            span = getattr(p, key)
            if span is not None:
                obj[key] = _sig(span.draw(rng), 2 if key != "damping" else 3)
    obj["friction"] = _sig(p.friction.draw(rng), 2)
    damage: dict[str, float] = {"max_pad_force_n": _sig(p.max_pad_force_n.draw(rng), 2)}
    if p.max_strain is not None and p.young_pa is not None:
        damage["max_strain"] = _sig(p.max_strain.draw(rng), 2)
    obj["damage"] = damage
    pl = p.placement
    obj["placement"] = {"x_mm": list(pl.x_mm), "y_mm": list(pl.y_mm), "yaw_deg": list(pl.yaw_deg)}
    obj["sources"] = list(family.sources)
    return obj


class _Dumper(yaml.SafeDumper):
    """Lists of numbers (sizes, colours, ranges) inline, everything else in block style."""


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    numeric = all(isinstance(v, (int, float)) or (isinstance(v, list) and all(isinstance(x, (int, float)) for x in v))
                  for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=numeric)


_Dumper.add_representer(list, _represent_list)


def object_text(family: Family, seed: int, k: int, obj: dict[str, Any]) -> str:
    header = (f"# Drawn from the product family '{family.name}', seed {seed}, item {k}: `vfgrasp sim generate "
              f"{family.name} --seed {seed} --count {k + 1}`\n# (or a larger count) writes it again, byte for byte.\n")
    body = yaml.dump(obj, Dumper=_Dumper, sort_keys=False, default_flow_style=False, width=4096, allow_unicode=True)
    return header + body


def generate(family: Family, count: int, seed: int) -> list[GeneratedItem]:
    """`count` items of `family` for `seed`, each parsed by the catalogue's `parse_object`."""
    out = []
    for k in range(count):
        obj = draw_object(family, seed, k)
        text = object_text(family, seed, k, obj)
        file = f"{obj['name']}.yaml"
        spec = parse_object(yamlsafe.load_text(text, file), file)
        out.append(GeneratedItem(obj["name"], text, spec))
    return out


def write_items(items: list[GeneratedItem], out_dir: Path) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for item in items:
        path = out_dir / f"{item.name}.yaml"
        path.write_bytes(item.text.encode("utf-8"))
        paths.append(path)
    return paths
