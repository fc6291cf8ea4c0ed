"""Checking a product family file (the schema is in `drivers/sim/family.py`): every range against
the catalogue's own limits, every problem reported at once with its file, line and key."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from drivers.sim.catalogue import (
    AXES,
    SHAPES,
    SOFT_SHAPES,
    Checker,
    Placement,
    bgr_to_hsv,
    dot_color,
    in_hand_range,
)
from drivers.sim.family_types import (
    AXIS_SHAPES,
    HSV_MARGIN,
    MAX_MASS_G,
    MAX_X_MM,
    SIZE_RANGE_MM,
    SOFT_KEYS,
    ColourSource,
    Family,
    Properties,
    SizeRule,
    Span,
    TextureRange,
    Variant,
    envelope_volume_cm3,
    size_bounds,
)
from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import ObjectFileError, Problem, did_you_mean
from vfgrasp_bt.core.types import HAND_APPEARANCE

_TOP_KEYS = ("name", "description", "variants", "sources")
_VARIANT_KEYS = ("label", "weight", "shape", "axis", "size_mm")
_PROPERTY_KEYS = ("mass_g", "density_g_cm3", "young_pa", "poisson", "damping", "yield_strain", "friction",
                  "damage", "appearance", "placement")
_MERGED = ("damage", "appearance", "placement")
# key: (low, high, strictly above low, unit): the catalogue's limits
_BOUNDS: dict[str, tuple[float, float, bool, str]] = {
    "mass_g": (0.0, MAX_MASS_G, True, "g"), "density_g_cm3": (0.0, 5.0, True, "g/cm^3"),
    "young_pa": (0.0, 1e9, True, "Pa"), "poisson": (0.0, 0.49, False, ""), "damping": (0.0, 1.0, False, "s"),
    "yield_strain": (0.0, 1.0, True, ""), "friction": (0.0, 3.0, True, ""),
    "max_pad_force_n": (0.0, 500.0, True, "N"), "max_strain": (0.0, 1.0, True, ""),
    "dots": (0.0, 0.5, True, ""), "texels": (4.0, 256.0, False, ""), "contrast": (0.0, 0.9, True, ""),
    "ratio": (0.0, 100.0, True, ""),
}


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _span(c: Checker, data: Mapping[str, Any], key: str, prefix: str, bound: str | None = None,
          log: bool = False) -> Span | None:
    """A RANGE at data[key] ([low, high] or one number) within the catalogue's bounds, or None."""
    full = f"{prefix}{key}"
    value = data[key]
    where = yamlsafe.loc_of(data, key)
    low, high, strict, unit = _BOUNDS[bound or key]
    shown = f" {unit}" if unit else ""
    if _is_number(value):
        lo = hi = float(value)
    elif isinstance(value, list) and len(value) == 2 and all(_is_number(v) for v in value):
        lo, hi = float(value[0]), float(value[1])
    else:
        c.add(where, f"'{full}' must be a number or a [low, high] range{f' ({unit})' if unit else ''}, "
                     f"got {value!r}", full)
        return None
    if lo > hi:
        c.add(where, f"'{full}' low {lo:g}{shown} is above high {hi:g}{shown}", full)
        return None
    if (lo <= low if strict else lo < low) or hi > high:
        c.add(where, f"'{full}' must stay {'above' if strict else 'at least'} {low:g}{shown} and at most "
                     f"{high:g}{shown}, got [{lo:g}, {hi:g}]", full)
        return None
    return Span(lo, hi, log)


def _weights(c: Checker, data: Mapping[str, Any], key: str, prefix: str, choices: tuple[str, ...],
             default: str | None) -> tuple[tuple[str, float], ...]:
    """A name or a mapping name -> weight (> 0) at data[key]."""
    full = f"{prefix}{key}"
    if key not in data:
        if default is None:
            c.add(yamlsafe.loc_of(data), f"missing required key '{full}'", full)
            return ()
        return ((default, 1.0),)
    value = data[key]
    where = yamlsafe.loc_of(data, key)
    items = {value: 1.0} if isinstance(value, str) else value
    if not isinstance(items, Mapping) or not items:
        c.add(where, f"'{full}' must be one of {', '.join(choices)} or a mapping of them to weights, "
                     f"got {value!r}", full)
        return ()
    out = []
    for name, weight in items.items():
        if name not in choices:
            c.add(where, f"'{full}' must be one of {', '.join(choices)}, got '{name}'"
                         f"{did_you_mean(str(name), choices)}", full)
        elif not _is_number(weight) or weight <= 0:
            c.add(where, f"'{full}' weight of '{name}' must be a positive number, got {weight!r}", full)
        else:
            out.append((str(name), float(weight)))
    return tuple(out)


def _sizes(c: Checker, data: Mapping[str, Any], prefix: str) -> tuple[tuple[str, SizeRule], ...]:
    full = f"{prefix}size_mm"
    raw = data.get("size_mm")
    if raw is None:
        c.add(yamlsafe.loc_of(data), f"missing required key '{full}'", full)
        return ()
    if not isinstance(raw, Mapping):
        c.add(yamlsafe.loc_of(data, "size_mm"), f"'{full}' must be a mapping {{x, y, z}} of sizes", full)
        return ()
    c.keys(raw, AXES, f"{full}.")
    rules: dict[str, SizeRule] = {}
    for axis in AXES:
        key = f"{full}.{axis}"
        if axis not in raw:
            c.add(yamlsafe.loc_of(raw), f"missing required key '{key}'", key)
            continue
        value = raw[axis]
        if isinstance(value, Mapping):
            c.keys(value, ("of", "ratio"), f"{key}.")
            of = value.get("of")
            if of not in AXES or of == axis:
                c.add(yamlsafe.loc_of(value, "of") if "of" in value else yamlsafe.loc_of(raw, axis),
                      f"'{key}.of' must name another axis (x, y or z), got {of!r}", f"{key}.of")
                continue
            ratio = _span(c, value, "ratio", f"{key}.") if "ratio" in value else Span(1.0, 1.0)
            if ratio is not None:
                rules[axis] = SizeRule(of=str(of), ratio=ratio)
        else:
            lo, hi = SIZE_RANGE_MM
            span = _size_span(c, raw, axis, key)
            if span is not None:
                if span.low < lo or span.high > hi:
                    c.add(yamlsafe.loc_of(raw, axis), f"'{key}' must stay within {lo:g}..{hi:g} mm, got "
                                                      f"[{span.low:g}, {span.high:g}]", key)
                else:
                    rules[axis] = SizeRule(span=span)
    if len(rules) < 3:
        return ()
    order: list[str] = [a for a in AXES if rules[a].span is not None]
    for _ in range(3):
        order += [a for a in AXES if a not in order and rules[a].of in order]
    if len(order) < 3:
        c.add(yamlsafe.loc_of(data, "size_mm"), f"'{full}' aspect rules go round in a circle "
                                                f"({', '.join(a for a in AXES if a not in order)})", full)
        return ()
    return tuple((a, rules[a]) for a in order)


def _size_span(c: Checker, raw: Mapping[str, Any], axis: str, key: str) -> Span | None:
    value = raw[axis]
    if _is_number(value):
        return Span(float(value), float(value))
    if isinstance(value, list) and len(value) == 2 and all(_is_number(v) for v in value) and value[0] <= value[1]:
        return Span(float(value[0]), float(value[1]))
    c.add(yamlsafe.loc_of(raw, axis), f"'{key}' must be a size in mm, a [low, high] range or an aspect rule "
                                      f"{{of: AXIS, ratio: [low, high]}}, got {value!r}", key)
    return None




def _hsv_clear_of_hand(box: tuple[Span, Span, Span]) -> bool:
    lo, hi = HAND_APPEARANCE.hsv_low, HAND_APPEARANCE.hsv_high
    return any(span.high < lo[i] - HSV_MARGIN[i] or span.low > hi[i] + HSV_MARGIN[i]
               for i, span in enumerate(box))


def _colours(c: Checker, app: Mapping[str, Any], contrasts: tuple[float, ...]) -> tuple[ColourSource, ...]:
    raw = app.get("colors")
    if not isinstance(raw, list) or not 1 <= len(raw) <= 4:
        c.add(yamlsafe.loc_of(app, "colors") if "colors" in app else yamlsafe.loc_of(app),
              f"'appearance.colors' must be a list of 1 to 4 colour entries ({{palette: ...}} or {{hsv: ...}}), "
              f"got {raw!r}", "appearance.colors")
        return ()
    out = []
    for i, entry in enumerate(raw):
        where = yamlsafe.loc_of(raw, i)
        key = f"appearance.colors[{i}]"
        if not isinstance(entry, Mapping) or len(entry) != 1 or next(iter(entry)) not in ("palette", "hsv"):
            c.add(where, f"'{key}' must be {{palette: [[b, g, r], ...]}} or {{hsv: {{h, s, v}}}}, got {entry!r}", key)
            continue
        if "palette" in entry:
            pal = entry["palette"]
            ok = isinstance(pal, list) and pal and all(
                isinstance(col, list) and len(col) == 3 and all(
                    isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= 255 for v in col) for col in pal)
            if not ok:
                c.add(yamlsafe.loc_of(entry, "palette"), f"'{key}.palette' must be a list of [b, g, r] colours "
                                                         f"(0..255), got {pal!r}", f"{key}.palette")
                continue
            colours = tuple((col[0], col[1], col[2]) for col in pal)
            for col in colours:
                shades = [col, *(dot_color(col, k) for k in contrasts)]
                if any(in_hand_range(s) for s in shades):
                    c.add(yamlsafe.loc_of(entry, "palette"),
                          f"colour {list(col)} (HSV {list(bgr_to_hsv(col))}) or its texture dots fall in the hand's "
                          f"HSV range {list(HAND_APPEARANCE.hsv_low)}-{list(HAND_APPEARANCE.hsv_high)}",
                          f"{key}.palette")
            out.append(ColourSource(palette=colours))
        else:
            box = entry["hsv"]
            if not isinstance(box, Mapping) or set(box) != {"h", "s", "v"}:
                c.add(yamlsafe.loc_of(entry, "hsv"), f"'{key}.hsv' must be {{h: RANGE, s: RANGE, v: RANGE}}",
                      f"{key}.hsv")
                continue
            spans = []
            for ch, top in (("h", 179), ("s", 255), ("v", 255)):
                v = box[ch]
                pair = [v, v] if _is_number(v) else v
                if (not isinstance(pair, list) or len(pair) != 2 or not all(isinstance(p, int) for p in pair)
                        or not 0 <= pair[0] <= pair[1] <= top):
                    c.add(yamlsafe.loc_of(box, ch), f"'{key}.hsv.{ch}' must be whole numbers [low, high] in "
                                                    f"0..{top}, got {v!r}", f"{key}.hsv.{ch}")
                    break
                spans.append(Span(float(pair[0]), float(pair[1])))
            if len(spans) < 3:
                continue
            hsv = (spans[0], spans[1], spans[2])
            if not _hsv_clear_of_hand(hsv):
                c.add(yamlsafe.loc_of(entry, "hsv"),
                      f"'{key}.hsv' overlaps the hand's HSV range {list(HAND_APPEARANCE.hsv_low)}-"
                      f"{list(HAND_APPEARANCE.hsv_high)} (keep H, S or V at least {list(HSV_MARGIN)} clear)",
                      f"{key}.hsv")
            out.append(ColourSource(hsv=hsv))
    return tuple(out)


def _texture(c: Checker, app: Mapping[str, Any]) -> TextureRange | None:
    if "texture" not in app or app["texture"] in (None, False, "none"):
        return None
    tex = app["texture"]
    if not isinstance(tex, Mapping):
        c.add(yamlsafe.loc_of(app, "texture"), "'appearance.texture' must be {dots, texels, contrast} or none",
              "appearance.texture")
        return None
    c.keys(tex, ("dots", "texels", "contrast"), "appearance.texture.")
    spans = {}
    for key, default in (("dots", 0.12), ("texels", 40.0), ("contrast", 0.45)):
        spans[key] = _span(c, tex, key, "appearance.texture.") if key in tex else Span(default, default)
    if any(s is None for s in spans.values()):
        return None
    return TextureRange(spans["dots"], spans["texels"], spans["contrast"])  # type: ignore[arg-type]


def _placement(c: Checker, data: Mapping[str, Any]) -> Placement:
    plc = c.mapping(data, "placement")
    c.keys(plc, ("x_mm", "y_mm", "yaw_deg"), "placement.")
    p = Placement(c.range_pair(plc, "x_mm", "placement.", "mm"), c.range_pair(plc, "y_mm", "placement.", "mm"),
                  c.range_pair(plc, "yaw_deg", "placement.", "deg"))
    for key, (lo, hi) in (("x_mm", p.x_mm), ("y_mm", p.y_mm)):
        if max(abs(lo), abs(hi)) > 20.0:
            c.add(yamlsafe.loc_of(plc, key), f"'placement.{key}' must stay within +-20 mm (the item must land "
                                             f"between the open fingers), got [{lo:g}, {hi:g}]", f"placement.{key}")
    return p


def _properties(c: Checker, data: Mapping[str, Any]) -> Properties | None:
    """The ranges of one variant (`data`: the family's and the variant's keys merged); None when
    they have problems (added to `c`)."""
    before = len(c.problems)
    spans: dict[str, Span | None] = {}
    rigid = data.get("young_pa") == "rigid"
    if "young_pa" not in data:
        c.add(yamlsafe.loc_of(data), "missing required key 'young_pa' (a range in Pa, or rigid)", "young_pa")
    elif not rigid:
        spans["young_pa"] = _span(c, data, "young_pa", "", log=True)
    for key in SOFT_KEYS:
        if key not in data:
            continue
        if rigid:
            c.add(yamlsafe.loc_of(data, key), f"'{key}' needs young_pa (a rigid item has none)", key)
        else:
            spans[key] = _span(c, data, key, "")
    if ("mass_g" in data) == ("density_g_cm3" in data):
        c.add(yamlsafe.loc_of(data), "give exactly one of 'mass_g' and 'density_g_cm3'", "mass_g")
    for key in ("mass_g", "density_g_cm3", "friction"):
        if key in data:
            spans[key] = _span(c, data, key, "")
        elif key == "friction":
            c.add(yamlsafe.loc_of(data), "missing required key 'friction'", "friction")
    dmg = c.mapping(data, "damage")
    c.keys(dmg, ("max_pad_force_n", "max_strain"), "damage.")
    if "max_pad_force_n" in dmg:
        spans["max_pad_force_n"] = _span(c, dmg, "max_pad_force_n", "damage.")
    elif "damage" in data:
        c.add(yamlsafe.loc_of(dmg), "missing required key 'damage.max_pad_force_n'", "damage.max_pad_force_n")
    if "max_strain" in dmg:
        if not rigid:
            spans["max_strain"] = _span(c, dmg, "max_strain", "damage.")
        else:
            c.add(yamlsafe.loc_of(dmg, "max_strain"), "'damage.max_strain' needs young_pa (a rigid item does "
                                                      "not deform)", "damage.max_strain")
    app = c.mapping(data, "appearance")
    c.keys(app, ("colors", "texture"), "appearance.")
    texture = _texture(c, app)
    contrasts = (texture.contrast.low, (texture.contrast.low + texture.contrast.high) / 2,
                 texture.contrast.high) if texture else ()
    colours = _colours(c, app, contrasts) if "appearance" in data else ()
    placement = _placement(c, data)
    needed = ("friction", "max_pad_force_n", "mass_g" if "mass_g" in data else "density_g_cm3")
    if any(spans.get(k) is None for k in needed) or not colours or len(c.problems) > before:
        return None
    return Properties(friction=spans["friction"], max_pad_force_n=spans["max_pad_force_n"],  # type: ignore[arg-type]
                      colors=colours, placement=placement, mass_g=spans.get("mass_g"),
                      density_g_cm3=spans.get("density_g_cm3"), young_pa=spans.get("young_pa"),
                      poisson=spans.get("poisson"), damping=spans.get("damping"),
                      yield_strain=spans.get("yield_strain"), max_strain=spans.get("max_strain"), texture=texture)


def _merge(family: Mapping[str, Any], variant: Mapping[str, Any]) -> yamlsafe.LocDict:
    """A variant's ranges: its own keys over the family's. A mass or a density replaces both of the
    family's; a rigid variant drops the family's soft-only ranges."""
    drop: tuple[str, ...] = ()
    if "mass_g" in variant or "density_g_cm3" in variant:
        drop += ("mass_g", "density_g_cm3")
    rigid = variant.get("young_pa") == "rigid"
    if rigid:
        drop += SOFT_KEYS
    base = yamlsafe.located_copy(family, drop)
    if rigid and isinstance(base.get("damage"), Mapping):
        base["damage"] = yamlsafe.located_copy(base["damage"], ("max_strain",))
    merged = yamlsafe.located_overlay(base, {k: v for k, v in variant.items() if k in _PROPERTY_KEYS})
    merged.loc = yamlsafe.loc_of(variant)
    for key in _MERGED:
        if isinstance(base.get(key), Mapping) and isinstance(variant.get(key), Mapping):
            merged[key] = yamlsafe.located_overlay(base[key], variant[key])
    for k in variant:
        if k in _PROPERTY_KEYS and isinstance(variant, yamlsafe.LocDict):
            merged.key_locs[k], merged.value_locs[k] = variant.key_loc(k), variant.value_loc(k)
    return merged


def _variant(c: Checker, family: Mapping[str, Any], raw: Any, i: int) -> Variant | None:
    where = f"variants[{i}]."
    if not isinstance(raw, Mapping):
        c.add(yamlsafe.loc_of(family["variants"], i), f"'variants[{i}]' must be a mapping", f"variants[{i}]")
        return None
    c.keys(raw, _VARIANT_KEYS + _PROPERTY_KEYS, where)
    weight = c.number(raw, "weight", where, low=0.0, required=False, default=1.0)
    shapes = _weights(c, raw, "shape", where, SHAPES, None)
    axes = _weights(c, raw, "axis", where, AXES, "z")
    if "axis" in raw and not any(s in AXIS_SHAPES for s, _ in shapes):
        c.add(yamlsafe.loc_of(raw, "axis"), f"'{where}axis' applies to {' and '.join(AXIS_SHAPES)} only",
              f"{where}axis")
    sizes = _sizes(c, raw, where)
    label = raw.get("label", f"variant {i + 1}")
    if not isinstance(label, str):
        c.add(yamlsafe.loc_of(raw, "label"), f"'{where}label' must be a string", f"{where}label")
    merged = _merge(family, raw)
    props = _properties(c, merged)
    if weight is None or not shapes or not sizes or props is None:
        return None
    bounds = size_bounds(sizes)
    vloc = yamlsafe.loc_of(raw, "size_mm")
    for axis, (lo, hi) in bounds.items():
        if lo < SIZE_RANGE_MM[0] or hi > SIZE_RANGE_MM[1]:
            c.add(vloc, f"'{where}size_mm.{axis}' can reach [{lo:g}, {hi:g}] mm, outside "
                        f"{SIZE_RANGE_MM[0]:g}..{SIZE_RANGE_MM[1]:g} mm", f"{where}size_mm")
    if bounds["x"][1] > MAX_X_MM:
        c.add(vloc, f"'{where}size_mm.x' can reach {bounds['x'][1]:g} mm: at most {MAX_X_MM:g} mm fit between "
                    "the open fingers", f"{where}size_mm")
    for shape, _ in shapes:
        if props.young_pa is not None and shape not in SOFT_SHAPES:
            c.add(yamlsafe.loc_of(raw, "shape"), f"a soft variant (young_pa) cannot have shape '{shape}'; soft "
                                                 f"shapes: {', '.join(SOFT_SHAPES)}", f"{where}shape")
        if shape == "thin_shell" and props.density_g_cm3 is not None:
            c.add(yamlsafe.loc_of(raw, "shape"), "a thin_shell needs mass_g (its envelope is mostly air, a "
                                                 "density says nothing)", f"{where}shape")
        if props.density_g_cm3 is not None:
            top = max(envelope_volume_cm3(shape, a, (bounds["x"][1], bounds["y"][1], bounds["z"][1]))
                      for a, _ in axes)
            if top * props.density_g_cm3.high > MAX_MASS_G:
                c.add(vloc, f"the largest '{shape}' of '{where.rstrip('.')}' would weigh "
                            f"{top * props.density_g_cm3.high:.0f} g (at most {MAX_MASS_G:g} g)", f"{where}size_mm")
    return Variant(str(label), float(weight), shapes, axes, sizes, props)


def parse_family(data: Any, file: str) -> Family:
    """Validate one loaded family file; raises ObjectFileError listing every problem."""
    if not isinstance(data, Mapping):
        raise ObjectFileError.at(file, "a family file must be a mapping")
    c = Checker(file)
    c.keys(data, _TOP_KEYS + _PROPERTY_KEYS, "")
    stem = Path(file).stem
    name = data.get("name", stem)
    if "name" not in data:
        c.add(yamlsafe.loc_of(data), "missing required key 'name'", "name")
    elif name != stem:
        c.add(yamlsafe.loc_of(data, "name"), f"name '{name}' must equal the file name '{stem}'", "name")
    description = data.get("description", "")
    if not isinstance(description, str):
        c.add(yamlsafe.loc_of(data, "description"), "'description' must be a string", "description")
    sources = data.get("sources")
    if not isinstance(sources, list) or not sources or not all(isinstance(s, str) and s for s in sources):
        c.add(yamlsafe.loc_of(data, "sources") if "sources" in data else yamlsafe.loc_of(data),
              "'sources' must be a non-empty list saying where the ranges come from", "sources")
    raw = data.get("variants")
    variants = []
    if not isinstance(raw, list) or not raw:
        c.add(yamlsafe.loc_of(data, "variants") if "variants" in data else yamlsafe.loc_of(data),
              "'variants' must be a non-empty list of {label, weight, shape, size_mm, ...}", "variants")
    else:
        for i, entry in enumerate(raw):
            v = _variant(c, data, entry, i)
            if v is not None:
                variants.append(v)
    if c.problems:
        seen: dict[tuple[str, str], Problem] = {}
        for p in c.problems:
            seen.setdefault((str(p.location), p.message), p)
        raise ObjectFileError(list(seen.values()))
    return Family(str(name), str(description), tuple(variants), tuple(sources), file)  # type: ignore[arg-type]

