"""The simulated-object catalogue: `drivers/sim/objects/*.yaml`, one object per file, validated.

Schema (units in the key names; `?` = optional):

```yaml
name: sausage                 # must equal the file's stem
description: Firm skin, slightly elastic.
shape: cylinder               # box | ellipsoid | cylinder | capsule | disc | thin_shell (rigid)
size_mm: [24, 110, 24]        # extent along x (the fingers' closing axis), y, z (up)
axis?: y                      # cylinder / capsule axis: x | y | z (default z)
mass_g: 50
appearance:
  colors_bgr: [[70, 90, 170]] # one or several; several = horizontal bands (rigid) or dots (soft)
  texture?: {dots: 0.12, texels: 40, contrast: 0.45}   # coarse random dots for optical flow
young_pa?: 2.0e5              # absent = rigid
poisson?: 0.3
damping?: 0.002               # flex elasticity damping (s), soft objects only
yield_strain?: 0.1            # plastic (permanent) set beyond this strain; absent = none
friction: 0.6                 # sliding friction coefficient against the pads
damage: {max_pad_force_n: 15, max_strain?: 0.3}
placement: {x_mm: [-4, 4], y_mm: [-4, 4], yaw_deg: [-10, 10]}   # randomisation ranges
sources?: ["where the numbers come from"]
```

No object may be coloured like the hand (`HAND_APPEARANCE` HSV range): perception would take it
for a finger. Object files from outside the package (a path, or a folder through `load_directory`;
`vfgrasp sim generate` writes them from the product families of `drivers/sim/family.py`) are held
to the same rules.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import FileProblem, Location, ObjectFileError, Problem, did_you_mean
from vfgrasp_bt.core.types import HAND_APPEARANCE

OBJECTS_DIR = Path(__file__).parent / "objects"
T = TypeVar("T")
SHAPES = ("box", "ellipsoid", "cylinder", "capsule", "disc", "thin_shell")
SOFT_SHAPES = ("box", "ellipsoid", "cylinder", "disc")
AXES = ("x", "y", "z")

_TOP_KEYS = ("name", "description", "shape", "size_mm", "axis", "mass_g", "appearance", "young_pa",
             "poisson", "damping", "yield_strain", "friction", "damage", "placement",
             "sources")
_REQUIRED = ("name", "shape", "size_mm", "mass_g", "appearance", "friction", "damage", "placement")
_APPEARANCE_KEYS = ("colors_bgr", "texture")
_TEXTURE_KEYS = ("dots", "texels", "contrast")
_DAMAGE_KEYS = ("max_pad_force_n", "max_strain")
_PLACEMENT_KEYS = ("x_mm", "y_mm", "yaw_deg")


@dataclass(frozen=True)
class Texture:
    """Coarse random-dot texture: fraction of dotted texels, texture size, dot darkness (0..1)."""

    dots: float = 0.12
    texels: int = 40
    contrast: float = 0.45


@dataclass(frozen=True)
class Appearance:
    colors_bgr: tuple[tuple[int, int, int], ...]
    texture: Texture | None = Texture()


@dataclass(frozen=True)
class DamageLimits:
    max_pad_force_n: float
    max_strain: float | None = None


@dataclass(frozen=True)
class Placement:
    """Randomisation ranges of the item's offset from the spot below the hand (mm, deg)."""

    x_mm: tuple[float, float] = (0.0, 0.0)
    y_mm: tuple[float, float] = (0.0, 0.0)
    yaw_deg: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class ObjectSpec:
    name: str
    shape: str
    size_mm: tuple[float, float, float]
    mass_g: float
    appearance: Appearance
    friction: float
    damage: DamageLimits
    placement: Placement
    description: str = ""
    axis: str = "z"
    young_pa: float | None = None
    poisson: float = 0.3
    damping: float = 0.002
    yield_strain: float | None = None
    sources: tuple[str, ...] = ()
    path: str = ""

    @property
    def soft(self) -> bool:
        return self.young_pa is not None

    @property
    def height_mm(self) -> float:
        return self.size_mm[2]


def bgr_to_hsv(color_bgr: tuple[int, int, int]) -> tuple[int, int, int]:
    """OpenCV HSV (H 0..179) of one BGR colour."""
    import cv2

    px = np.array([[color_bgr]], dtype=np.uint8)
    h, s, v = cv2.cvtColor(px, cv2.COLOR_BGR2HSV)[0, 0]
    return int(h), int(s), int(v)


def in_hand_range(color_bgr: tuple[int, int, int]) -> bool:
    lo, hi = HAND_APPEARANCE.hsv_low, HAND_APPEARANCE.hsv_high
    hsv = bgr_to_hsv(color_bgr)
    return all(lo[i] <= hsv[i] <= hi[i] for i in range(3))


def dot_color(color_bgr: tuple[int, int, int], contrast: float) -> tuple[int, int, int]:
    """The texture's dot colour: the base colour darkened by `contrast`."""
    return tuple(round(c * (1.0 - contrast)) for c in color_bgr)  # type: ignore[return-value]


class Checker:
    """Collects problems in one file so a user sees all of them at once."""

    def __init__(self, file: str):
        self.file = file
        self.problems: list[Problem] = []

    def add(self, where: Location, message: str, key: str) -> None:
        self.problems.append(Problem(where, message, key=key))

    def keys(self, data: Mapping[str, Any], allowed: tuple[str, ...], prefix: str) -> None:
        for k in data:
            if k not in allowed:
                self.add(data.key_loc(k) if isinstance(data, yamlsafe.LocDict) else Location(self.file),
                         f"unknown key '{prefix}{k}'{did_you_mean(str(k), allowed)}", f"{prefix}{k}")

    def number(self, data: Mapping[str, Any], key: str, prefix: str = "", *, low: float | None = None,
               high: float | None = None, unit: str = "", required: bool = True,
               default: float | None = None, strict_low: bool = True) -> float | None:
        full = f"{prefix}{key}"
        if key not in data:
            if required:
                self.add(yamlsafe.loc_of(data), f"missing required key '{full}'", full)
            return default
        value = data[key]
        where = yamlsafe.loc_of(data, key)
        shown = f" {unit}" if unit else ""
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            hint = ""
            if isinstance(value, str):
                try:
                    float(value)
                    hint = " (YAML reads 1.5e4 as text: write 1.5e+4 or 15000)"
                except ValueError:
                    pass
            self.add(where, f"'{full}' must be a number{f' ({unit})' if unit else ''}, got {value!r}"
                     f"{hint}", full)
            return default
        value = float(value)
        if low is not None and (value <= low if strict_low else value < low):
            bound = "above" if strict_low else "at least"
            self.add(where, f"'{full}' must be {bound} {low:g}{shown}, got {value:g}{shown}", full)
        if high is not None and value > high:
            self.add(where, f"'{full}' must be at most {high:g}{shown}, got {value:g}{shown}", full)
        return value

    def mapping(self, data: Mapping[str, Any], key: str, required: bool = True) -> Mapping[str, Any]:
        if key not in data:
            if required:
                self.add(yamlsafe.loc_of(data), f"missing required key '{key}'", key)
            return {}
        value = data[key]
        if not isinstance(value, Mapping):
            self.add(yamlsafe.loc_of(data, key), f"'{key}' must be a mapping", key)
            return {}
        return value

    def range_pair(self, data: Mapping[str, Any], key: str, prefix: str,
                   unit: str) -> tuple[float, float]:
        full = f"{prefix}{key}"
        if key not in data:
            return (0.0, 0.0)
        value = data[key]
        where = yamlsafe.loc_of(data, key)
        if (not isinstance(value, list) or len(value) != 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
            self.add(where, f"'{full}' must be a [low, high] pair of numbers ({unit}), got {value!r}",
                     full)
            return (0.0, 0.0)
        low, high = float(value[0]), float(value[1])
        if low > high:
            self.add(where, f"'{full}' low {low:g} {unit} is above high {high:g} {unit}", full)
        return (low, high)


def parse_object(data: Any, file: str) -> ObjectSpec:
    """Validate one loaded object file; raises ObjectFileError listing every problem."""
    c = Checker(file)
    if not isinstance(data, Mapping):
        raise ObjectFileError.at(file, "an object file must be a mapping")
    c.keys(data, _TOP_KEYS, "")
    for k in _REQUIRED:
        if k not in data:
            c.add(yamlsafe.loc_of(data), f"missing required key '{k}'", k)
    stem = Path(file).stem
    name = data.get("name", stem)
    if "name" in data and name != stem:
        c.add(yamlsafe.loc_of(data, "name"), f"name '{name}' must equal the file name '{stem}'", "name")
    shape = data.get("shape", "box")
    if shape not in SHAPES:
        c.add(yamlsafe.loc_of(data, "shape"),
              f"shape must be one of {', '.join(SHAPES)}, got '{shape}'{did_you_mean(str(shape), SHAPES)}",
              "shape")
        shape = "box"
    size = data.get("size_mm", [10, 10, 10])
    if (not isinstance(size, list) or len(size) != 3
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in size)
            or not all(1.0 <= float(v) <= 300.0 for v in size)):
        c.add(yamlsafe.loc_of(data, "size_mm"),
              f"'size_mm' must be three numbers [x, y, z] in mm between 1 and 300, got {size!r}",
              "size_mm")
        size = [10, 10, 10]
    axis = data.get("axis", "z")
    if axis not in AXES:
        c.add(yamlsafe.loc_of(data, "axis"), f"axis must be one of x, y, z, got {axis!r}", "axis")
        axis = "z"
    mass = c.number(data, "mass_g", low=0.0, high=2000.0, unit="g", required=False, default=10.0)
    friction = c.number(data, "friction", low=0.0, high=3.0, required=False, default=0.5)
    young = c.number(data, "young_pa", low=0.0, high=1e9, unit="Pa", required=False)
    poisson = c.number(data, "poisson", low=0.0, high=0.49, required=False, default=0.3,
                       strict_low=False)
    damping = c.number(data, "damping", low=0.0, high=1.0, unit="s", required=False, default=0.002,
                       strict_low=False)
    yield_strain = c.number(data, "yield_strain", low=0.0, high=1.0, required=False)
    if young is not None and shape not in SOFT_SHAPES:
        c.add(yamlsafe.loc_of(data, "young_pa"),
              f"a soft object (young_pa) cannot have shape '{shape}'; soft shapes: "
              f"{', '.join(SOFT_SHAPES)}", "young_pa")
    if "young_pa" not in data:
        for k in ("yield_strain", "damping", "poisson"):
            if k in data:
                c.add(yamlsafe.loc_of(data, k), f"'{k}' needs 'young_pa' (a rigid object has none)", k)

    app = c.mapping(data, "appearance", required=False)
    c.keys(app, _APPEARANCE_KEYS, "appearance.")
    colors: list[tuple[int, int, int]] = []
    raw_colors = app.get("colors_bgr")
    if "appearance" in data and raw_colors is None:
        c.add(yamlsafe.loc_of(app), "missing required key 'appearance.colors_bgr'", "appearance.colors_bgr")
    elif raw_colors is not None:
        ok = isinstance(raw_colors, list) and 1 <= len(raw_colors) <= 4
        for col in raw_colors if ok else []:
            if (isinstance(col, list) and len(col) == 3
                    and all(isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= 255
                            for v in col)):
                colors.append((col[0], col[1], col[2]))
            else:
                ok = False
        if not ok:
            c.add(yamlsafe.loc_of(app, "colors_bgr"),
                  "'appearance.colors_bgr' must be a list of 1 to 4 [b, g, r] colours (0..255), "
                  f"got {raw_colors!r}", "appearance.colors_bgr")
    texture: Texture | None = Texture()
    if "texture" in app:
        tex = app["texture"]
        if tex in (None, False, "none"):
            texture = None
        elif isinstance(tex, Mapping):
            c.keys(tex, _TEXTURE_KEYS, "appearance.texture.")
            dots = c.number(tex, "dots", "appearance.texture.", low=0.0, high=0.5, required=False,
                            default=0.12)
            texels = c.number(tex, "texels", "appearance.texture.", low=4.0, high=256.0,
                              required=False, default=40.0, strict_low=False)
            contrast = c.number(tex, "contrast", "appearance.texture.", low=0.0, high=0.9,
                                required=False, default=0.45)
            texture = Texture(float(dots or 0.12), int(texels or 40), float(contrast or 0.45))
        else:
            c.add(yamlsafe.loc_of(app, "texture"),
                  "'appearance.texture' must be a mapping {dots, texels, contrast} or none",
                  "appearance.texture")
    for col in colors:
        shades = [col] + ([dot_color(col, texture.contrast)] if texture else [])
        for shade in shades:
            if in_hand_range(shade):
                c.add(yamlsafe.loc_of(app, "colors_bgr"),
                      f"colour {list(shade)} (HSV {list(bgr_to_hsv(shade))}) falls in the hand's HSV "
                      f"range {list(HAND_APPEARANCE.hsv_low)}-{list(HAND_APPEARANCE.hsv_high)}: "
                      "perception would take the object for a finger", "appearance.colors_bgr")
                break

    dmg = c.mapping(data, "damage", required=False)
    c.keys(dmg, _DAMAGE_KEYS, "damage.")
    max_force = c.number(dmg, "max_pad_force_n", "damage.", low=0.0, high=500.0, unit="N",
                         required="damage" in data, default=100.0)
    max_strain = c.number(dmg, "max_strain", "damage.", low=0.0, high=1.0, required=False)
    if max_strain is not None and "young_pa" not in data:
        c.add(yamlsafe.loc_of(dmg, "max_strain"),
              "'damage.max_strain' needs 'young_pa' (a rigid object does not deform)", "damage.max_strain")

    plc = c.mapping(data, "placement", required=False)
    c.keys(plc, _PLACEMENT_KEYS, "placement.")
    placement = Placement(c.range_pair(plc, "x_mm", "placement.", "mm"),
                          c.range_pair(plc, "y_mm", "placement.", "mm"),
                          c.range_pair(plc, "yaw_deg", "placement.", "deg"))
    for key, (lo, hi) in (("x_mm", placement.x_mm), ("y_mm", placement.y_mm)):
        if max(abs(lo), abs(hi)) > 20.0:
            c.add(yamlsafe.loc_of(plc, key),
                  f"'placement.{key}' must stay within +-20 mm (the item must land between the open "
                  f"fingers), got [{lo:g}, {hi:g}]", f"placement.{key}")
    if isinstance(size, list) and float(size[0]) > 90.0:
        c.add(yamlsafe.loc_of(data, "size_mm"),
              f"x size {float(size[0]):g} mm does not fit between the open fingers (at most 90 mm)",
              "size_mm")

    sources = data.get("sources", [])
    if not isinstance(sources, list) or not all(isinstance(s, str) for s in sources):
        c.add(yamlsafe.loc_of(data, "sources"), "'sources' must be a list of strings", "sources")
        sources = []
    description = data.get("description", "")
    if not isinstance(description, str):
        c.add(yamlsafe.loc_of(data, "description"), "'description' must be a string", "description")
        description = ""

    if c.problems:
        raise ObjectFileError(c.problems)
    return ObjectSpec(
        name=str(name), shape=str(shape), size_mm=(float(size[0]), float(size[1]), float(size[2])),
        mass_g=float(mass or 10.0), appearance=Appearance(tuple(colors), texture),
        friction=float(friction or 0.5),
        damage=DamageLimits(float(max_force or 100.0), max_strain),
        placement=placement, description=description, axis=str(axis), young_pa=young,
        poisson=float(poisson if poisson is not None else 0.3),
        damping=float(damping if damping is not None else 0.002), yield_strain=yield_strain,
        sources=tuple(sources), path=file)


def read_yaml(path: str | Path) -> Any:
    """A file's YAML; its problems as an ObjectFileError (file:line:column)."""
    try:
        return yamlsafe.load_file(path)
    except ObjectFileError:
        raise
    except FileProblem as e:
        raise ObjectFileError(e.problems) from None


def yaml_names(directory: Path) -> list[str]:
    """The stems of a folder's YAML files, sorted."""
    return sorted(p.stem for p in directory.glob("*.yaml"))


def load_named(name: str, directory: Path, load_file: Callable[[str | Path], T], what: str, plural: str) -> T:
    """A file of `directory` by name, or a path to a YAML file; an unknown name says the near miss
    and every name there is."""
    if name.endswith((".yaml", ".yml")):
        return load_file(name)
    path = directory / f"{name}.yaml"
    if not path.exists():
        names = yaml_names(directory)
        raise ObjectFileError.at(name, f"no such {what}{did_you_mean(name, names)}; {plural}: {', '.join(names)}")
    return load_file(path)


def load_object_file(path: str | Path) -> ObjectSpec:
    return parse_object(read_yaml(path), str(path))


def object_names(directory: Path = OBJECTS_DIR) -> list[str]:
    return yaml_names(directory)


def load_object(name: str, directory: Path = OBJECTS_DIR) -> ObjectSpec:
    """A catalogue object by name ('sausage') or a path to an object YAML file."""
    return load_named(name, directory, load_object_file, "object in the catalogue", "objects")


def load_directory(directory: str | Path) -> list[ObjectSpec]:
    """Every object file in a folder of the user's, all checked (like `load_catalogue`); a missing
    or empty folder is an error too."""
    path = Path(directory)
    if not path.is_dir():
        raise ObjectFileError.at(str(directory), "no such folder")
    if not object_names(path):
        raise ObjectFileError.at(str(directory), "no object files (*.yaml) in this folder")
    return load_catalogue(path)


def load_each(paths: Iterable[Path], load: Callable[[Path], T]) -> list[T]:
    """`load` every file, all of them checked: the problems of every file are raised together."""
    out: list[T] = []
    problems: list[Problem] = []
    for path in paths:
        try:
            out.append(load(path))
        except FileProblem as e:
            problems.extend(e.problems)
    if problems:
        raise ObjectFileError(problems)
    return out


def load_catalogue(directory: Path = OBJECTS_DIR) -> list[ObjectSpec]:
    """Every object, all files checked; problems of all files are raised together."""
    return load_each((directory / f"{name}.yaml" for name in object_names(directory)), load_object_file)
