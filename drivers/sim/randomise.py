"""Domain randomisation of the simulated cell, per seed: the item's mass, friction, size, modulus and
damage limits drawn around its file's values, its colours jittered, the lights' intensity and
direction, and colour noise on the camera image.

Config (`randomise:` in a sim cell file; off unless `enabled: true`): each amount is the relative
half-width of a uniform draw around the file's value (`mass: 0.15` draws x [0.85, 1.15]). The draws
come from streams of their own (the item's: `[seed, crc32(name), tag]`, so that items of one seed
differ; the scene's and the camera's: `[seed, 0 or frame, tag]`), never from the placement's
(`[seed, feed]`) or the depth noise's, so with randomisation off every placement, frame and result
is what it is without this module. Ground truth judges with the drawn values.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from drivers.sim.catalogue import Appearance, DamageLimits, ObjectSpec, dot_color, in_hand_range
from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import Location, Problem
from vfgrasp_bt.core.yamlsafe import check_keys

OBJECT_TAG = 0xD0A1
SCENE_TAG = 0xD0A2
RGB_NOISE_TAG = 0xD0A3
MAX_X_MM = 90.0

# key: (default, low, high, meaning)
_AMOUNTS: dict[str, tuple[float, float, float, str]] = {
    "mass": (0.15, 0.0, 0.9, "relative"),
    "friction": (0.20, 0.0, 0.9, "relative"),
    "size": (0.08, 0.0, 0.5, "relative"),
    "young": (0.25, 0.0, 0.9, "relative"),
    "damage": (0.25, 0.0, 0.9, "relative"),
    "colour": (0.06, 0.0, 0.5, "relative, per colour channel"),
    "lighting": (0.20, 0.0, 0.9, "relative"),
    "light_tilt_deg": (10.0, 0.0, 45.0, "deg"),
    "rgb_noise_sigma": (2.0, 0.0, 50.0, "grey levels"),
}
RANDOMISE_KEYS = ("enabled", *_AMOUNTS)


@dataclass(frozen=True)
class Randomisation:
    """What is drawn per seed and how widely (see the module docstring)."""

    enabled: bool = False
    mass: float = 0.15
    friction: float = 0.20
    size: float = 0.08
    young: float = 0.25
    damage: float = 0.25
    colour: float = 0.06
    lighting: float = 0.20
    light_tilt_deg: float = 10.0
    rgb_noise_sigma: float = 2.0

    def as_config(self) -> dict[str, Any]:
        return asdict(self)


def parse_randomise(value: Any, file: str) -> tuple[Randomisation, list[Problem]]:
    """The `randomise:` section of a sim cell config (absent: off, default amounts)."""
    if value is None:
        return Randomisation(), []
    if not isinstance(value, Mapping):
        return Randomisation(), [Problem(Location(file), "randomise must be a mapping", key="randomise")]
    problems = check_keys(value, RANDOMISE_KEYS, file, "randomise.")
    enabled = value.get("enabled", False)
    if not isinstance(enabled, bool):
        problems.append(Problem(_where(value, "enabled", file), f"randomise.enabled must be true or false, "
                                                                 f"got {enabled!r}", key="randomise.enabled"))
    amounts: dict[str, float] = {}
    for key, (default, low, high, unit) in _AMOUNTS.items():
        v = value.get(key, default)
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or not low <= v <= high:
            problems.append(Problem(_where(value, key, file), f"randomise.{key} must be a number in "
                                                              f"[{low:g}, {high:g}] ({unit}), got {v!r}",
                                    key=f"randomise.{key}"))
        else:
            amounts[key] = float(v)
    if problems:
        return Randomisation(), problems
    return Randomisation(enabled=bool(enabled), **amounts), []


def _where(mapping: Mapping[str, Any], key: str, file: str) -> Location:
    loc = yamlsafe.loc_of(mapping, key)
    return loc if loc.file != "<memory>" else Location(file)


def _factor(rng: np.random.Generator, amount: float) -> float:
    return 1.0 + float(rng.uniform(-amount, amount))


def _jitter_colour(rng: np.random.Generator, col: tuple[int, int, int], amount: float,
                   contrast: float | None) -> tuple[int, int, int]:
    """`col` with each channel scaled by its own draw; the file's colour if the jittered one (or its
    texture dots) would look like the hand."""
    factors = [_factor(rng, amount) for _ in range(3)]
    out = tuple(int(np.clip(round(c * f), 0, 255)) for c, f in zip(col, factors, strict=True))
    shades = [out] + ([dot_color(out, contrast)] if contrast is not None else [])  # type: ignore[list-item]
    return col if any(in_hand_range(s) for s in shades) else out  # type: ignore[return-value]


def randomise_object(spec: ObjectSpec, r: Randomisation, seed: int) -> tuple[ObjectSpec, dict[str, Any]]:
    """The item with its values drawn for `seed`, and what was drawn ({key: {file, drawn}})."""
    rng = np.random.default_rng([seed, zlib.crc32(spec.name.encode()), OBJECT_TAG])
    f_mass, f_friction, f_young, f_force, f_strain = (_factor(rng, a) for a in
                                                       (r.mass, r.friction, r.young, r.damage, r.damage))
    f_size = [_factor(rng, r.size) for _ in range(3)]
    size = list(spec.size_mm)
    for i in range(3):
        same = next((j for j in range(i) if spec.size_mm[j] == spec.size_mm[i]), i)  # round stays round
        size[i] = min(max(spec.size_mm[i] * f_size[same], 1.0), MAX_X_MM if i == 0 else 300.0)
    contrast = spec.appearance.texture.contrast if spec.appearance.texture else None
    colours = tuple(_jitter_colour(rng, c, r.colour, contrast) for c in spec.appearance.colors_bgr)
    mass = min(spec.mass_g * f_mass, 2000.0)
    friction = min(spec.friction * f_friction, 3.0)
    young = min(spec.young_pa * f_young, 1e9) if spec.young_pa is not None else None
    force = min(spec.damage.max_pad_force_n * f_force, 500.0)
    strain = min(spec.damage.max_strain * f_strain, 1.0) if spec.damage.max_strain is not None else None
    drawn = replace(spec, size_mm=(size[0], size[1], size[2]), mass_g=mass, friction=friction, young_pa=young,
                    damage=DamageLimits(force, strain), appearance=Appearance(colours, spec.appearance.texture))
    record: dict[str, Any] = {
        "seed": seed,
        "mass_g": {"file": spec.mass_g, "drawn": mass},
        "friction": {"file": spec.friction, "drawn": friction},
        "size_mm": {"file": list(spec.size_mm), "drawn": size},
        "max_pad_force_n": {"file": spec.damage.max_pad_force_n, "drawn": force},
        "colors_bgr": {"file": [list(c) for c in spec.appearance.colors_bgr], "drawn": [list(c) for c in colours]},
    }
    if young is not None:
        record["young_pa"] = {"file": spec.young_pa, "drawn": young}
    if strain is not None:
        record["max_strain"] = {"file": spec.damage.max_strain, "drawn": strain}
    return drawn, record


@dataclass(frozen=True)
class SceneJitter:
    """Per-seed lighting (intensity scale, tilt of the top light) and camera colour noise."""

    seed: int
    light_scale: float = 1.0
    light_tilt_deg: float = 0.0
    light_azimuth_deg: float = 0.0
    rgb_noise_sigma: float = 0.0

    @classmethod
    def draw(cls, r: Randomisation, seed: int) -> SceneJitter:
        rng = np.random.default_rng([seed, 0, SCENE_TAG])
        scale = _factor(rng, r.lighting)
        tilt = float(rng.uniform(0.0, r.light_tilt_deg))
        azimuth = float(rng.uniform(0.0, 360.0))
        return cls(seed, scale, tilt, azimuth, r.rgb_noise_sigma)

    def apply_lights(self, model: Any) -> None:
        """Scale every light and the headlight, and tilt the lights' direction (before the first forward)."""
        model.light_diffuse[:] = model.light_diffuse * self.light_scale
        model.light_specular[:] = model.light_specular * self.light_scale
        h = model.vis.headlight
        for channel in (h.ambient, h.diffuse, h.specular):
            channel[:] = channel * self.light_scale
        t, a = math.radians(self.light_tilt_deg), math.radians(self.light_azimuth_deg)
        for i in range(model.nlight):
            model.light_dir[i] = (math.sin(t) * math.cos(a), math.sin(t) * math.sin(a), -math.cos(t))

    def noisy(self, bgr: np.ndarray, frame_index: int) -> np.ndarray:
        """The frame with Gaussian colour noise; the noise of frame n depends only on the seed and n."""
        if self.rgb_noise_sigma <= 0:
            return bgr
        rng = np.random.default_rng([self.seed, frame_index, RGB_NOISE_TAG])
        noise = rng.standard_normal(bgr.shape, dtype=np.float32) * np.float32(self.rgb_noise_sigma)
        return np.clip(bgr.astype(np.float32) + noise, 0, 255).round().astype(np.uint8)

    def record(self) -> dict[str, Any]:
        return {"lighting": {"scale": self.light_scale, "tilt_deg": self.light_tilt_deg,
                             "azimuth_deg": self.light_azimuth_deg},
                "rgb_noise_sigma": self.rgb_noise_sigma}
