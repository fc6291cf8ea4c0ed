"""`make_sim_cell`: the MuJoCo cell from a config (`drivers/cells/sim.yaml`, kind `sim`).

Keys: `resolution` ("424x240" default, "640x480", "848x480"), `fps` (30; D405 profiles 6, 15, 30,
60, 90), `object` (catalogue name or object YAML path, default sausage), `seed` (placement and
noise), `placement_offset_mm` [dx, dy] (a fixed offset added to every drawn placement, in the
hand's frame: x along the closing axis, y across the fingers; default [0, 0]), `depth_noise`
{sigma_mm_at_1m, hole_fraction, edge_holes}, `randomise` (domain randomisation per seed,
`drivers/sim/randomise.py`; off unless `enabled: true`), `safe_state`. The runner, benches and
tests override the object, seed and randomisation without editing the file:
`make_sim_cell(config, object="tofu", seed=3, randomise=True)`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from drivers.cell import Cell, parse_safe_state
from drivers.force import make_force_source
from drivers.sim.catalogue import ObjectSpec, load_object, object_names
from drivers.sim.devices import SimArm, SimCamera, SimClock, SimFeeder, SimForce, SimHand
from drivers.sim.model import CONTACT_FLOOR_RANGE_G, DEFAULT_FLEX_MIN_VERTICES, FLEX_MIN_VERTICES_RANGE, CameraMount
from drivers.sim.noise import DepthNoise
from drivers.sim.randomise import Randomisation, SceneJitter, parse_randomise, randomise_object
from drivers.sim.truth import SimTruth
from drivers.sim.world import RESOLUTIONS, SimWorld
from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.camera_mount import CONFIG_KEY as CAMERA_KEY
from vfgrasp_bt.core.camera_mount import CameraInHand, parse_camera_in_hand
from vfgrasp_bt.core.errors import CellConfigError, FileProblem, Location, ObjectFileError, Problem
from vfgrasp_bt.core.yamlsafe import check_keys

SIM_KEYS = ("kind", "cell", "description", "resolution", "fps", "object", "seed", "depth_noise",
            "safe_state", "force", "placement_offset_mm", "flex_min_vertices",
            "contact_floor_mass_g", "randomise", CAMERA_KEY)
NOISE_KEYS = ("sigma_mm_at_1m", "hole_fraction", "edge_holes")
FPS_CHOICES = (6, 15, 30, 60, 90)
DEFAULT_OBJECT = "sausage"
MAX_PLACEMENT_OFFSET_MM = 50.0


def _where(config: Mapping[str, Any], key: str, file: str) -> Location:
    loc = yamlsafe.loc_of(config, key)
    return loc if loc.file != "<memory>" else Location(file)


def parse_resolution(value: Any) -> tuple[int, int] | None:
    if isinstance(value, str) and "x" in value:
        try:
            w, h = (int(v) for v in value.lower().split("x"))
        except ValueError:
            return None
        return (w, h) if (w, h) in RESOLUTIONS else None
    if isinstance(value, list) and len(value) == 2 and all(isinstance(v, int) for v in value):
        return (value[0], value[1]) if (value[0], value[1]) in RESOLUTIONS else None
    return None


def parse_placement_offset(value: Any) -> tuple[float, float] | None:
    """[dx, dy] in millimetres, each within +-MAX_PLACEMENT_OFFSET_MM; None when malformed."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        return None
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
               and abs(v) <= MAX_PLACEMENT_OFFSET_MM for v in value):
        return None
    return float(value[0]), float(value[1])


def _parse(config: Mapping[str, Any], file: str) -> dict[str, Any]:
    problems: list[Problem] = check_keys(config, SIM_KEYS, file)
    res = parse_resolution(config.get("resolution", "424x240"))
    if res is None:
        choices = ", ".join(f"{w}x{h}" for w, h in RESOLUTIONS)
        problems.append(Problem(_where(config, "resolution", file),
                                f"resolution must be one of {choices}, got {config.get('resolution')!r}",
                                key="resolution"))
    fps = config.get("fps", 30)
    if fps not in FPS_CHOICES or isinstance(fps, bool):
        problems.append(Problem(_where(config, "fps", file),
                                f"fps must be one of {', '.join(map(str, FPS_CHOICES))}, got {fps!r}",
                                key="fps"))
    seed = config.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        problems.append(Problem(_where(config, "seed", file),
                                f"seed must be a non-negative integer, got {seed!r}", key="seed"))
    obj = config.get("object", DEFAULT_OBJECT)
    if not isinstance(obj, str):
        problems.append(Problem(_where(config, "object", file),
                                f"object must be a catalogue name ({', '.join(object_names())}), "
                                f"got {obj!r}", key="object"))
    offset = parse_placement_offset(config.get("placement_offset_mm", [0.0, 0.0]))
    if offset is None:
        problems.append(Problem(_where(config, "placement_offset_mm", file),
                                f"placement_offset_mm must be [dx, dy] with numbers in "
                                f"[-{MAX_PLACEMENT_OFFSET_MM:g}, {MAX_PLACEMENT_OFFSET_MM:g}] mm, "
                                f"got {config.get('placement_offset_mm')!r}", key="placement_offset_mm"))
    lo, hi = FLEX_MIN_VERTICES_RANGE
    flex_min = config.get("flex_min_vertices", DEFAULT_FLEX_MIN_VERTICES)
    if not isinstance(flex_min, int) or isinstance(flex_min, bool) or not lo <= flex_min <= hi:
        problems.append(Problem(_where(config, "flex_min_vertices", file),
                                f"flex_min_vertices must be an integer in [{lo}, {hi}], got {flex_min!r}",
                                key="flex_min_vertices"))
    floor = config.get("contact_floor_mass_g", 0.0)
    f_lo, f_hi = CONTACT_FLOOR_RANGE_G
    if (not isinstance(floor, (int, float)) or isinstance(floor, bool) or not math.isfinite(floor)
            or not f_lo <= floor <= f_hi):
        problems.append(Problem(_where(config, "contact_floor_mass_g", file),
                                f"contact_floor_mass_g must be a number in [{f_lo:g}, {f_hi:g}] g (0: MuJoCo's "
                                f"default contact), got {floor!r}", key="contact_floor_mass_g"))
    default_mount = CameraMount()
    mount: CameraInHand | None = CameraInHand(tuple(v * 1000.0 for v in default_mount.pos_m),  # type: ignore[arg-type]
                                              tuple(v * 1000.0 for v in default_mount.target_m))  # type: ignore[arg-type]
    if CAMERA_KEY in config:
        mount, why = parse_camera_in_hand(config[CAMERA_KEY])
        if why is not None:
            problems.append(Problem(_where(config, CAMERA_KEY, file), why, key=CAMERA_KEY))
    noise_raw = config.get("depth_noise", {}) or {}
    noise = DepthNoise()
    if not isinstance(noise_raw, Mapping):
        problems.append(Problem(_where(config, "depth_noise", file), "depth_noise must be a mapping",
                                key="depth_noise"))
    else:
        problems += check_keys(noise_raw, NOISE_KEYS, file, "depth_noise.")
        sigma = noise_raw.get("sigma_mm_at_1m", 0.0)
        holes = noise_raw.get("hole_fraction", 0.0)
        edges = noise_raw.get("edge_holes", False)
        for key, value, low, high in (("sigma_mm_at_1m", sigma, 0.0, 100.0),
                                      ("hole_fraction", holes, 0.0, 0.5)):
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not low <= value <= high:
                problems.append(Problem(_where(noise_raw, key, file),
                                        f"depth_noise.{key} must be a number in [{low:g}, {high:g}], "
                                        f"got {value!r}", key=f"depth_noise.{key}"))
        if not isinstance(edges, bool):
            problems.append(Problem(_where(noise_raw, "edge_holes", file),
                                    f"depth_noise.edge_holes must be true or false, got {edges!r}",
                                    key="depth_noise.edge_holes"))
        if not problems:
            noise = DepthNoise(float(sigma), float(holes), bool(edges))
    randomisation, why = parse_randomise(config.get("randomise"), file)
    problems += why
    if problems:
        raise CellConfigError(problems)
    return {"resolution": res, "fps": float(fps), "seed": int(seed), "object": obj, "noise": noise,
            "placement_offset_mm": offset, "camera": mount, "flex_min_vertices": flex_min,
            "contact_floor_mass_g": float(floor) if isinstance(floor, (int, float)) else 0.0,
            "randomise": randomisation}


def make_sim_cell(config: Mapping[str, Any], object: str | ObjectSpec | None = None,  # noqa: A002
                  seed: int | None = None, randomise: bool | None = None) -> Cell:
    """The simulated cell; `object` / `seed` / `randomise` (on or off, with the config's amounts)
    override the config's without editing the file."""
    file = str(config.get("_path", "<cell>"))
    opts = _parse(config, file)
    chosen = object if object is not None else opts["object"]
    if isinstance(chosen, ObjectSpec):
        spec = chosen
    else:
        try:
            spec = load_object(str(chosen))
        except ObjectFileError as e:
            if object is None and "object" in config and len(e.problems) == 1 \
                    and e.problems[0].location.file == str(chosen):
                raise CellConfigError(Problem(_where(config, "object", file), e.problems[0].message,
                                              key="object")) from None
            raise
        except FileProblem as e:
            raise CellConfigError(e.problems) from None
    safe = parse_safe_state(config)  # type: ignore[arg-type]
    width, height = opts["resolution"]
    mount: CameraInHand = opts["camera"]
    chosen_seed = opts["seed"] if seed is None else int(seed)
    rand: Randomisation = opts["randomise"]
    if randomise is not None:
        rand = replace(rand, enabled=bool(randomise))
    jitter: SceneJitter | None = None
    randomised: dict[str, Any] | None = None
    if rand.enabled:
        spec, randomised = randomise_object(spec, rand, chosen_seed)
        jitter = SceneJitter.draw(rand, chosen_seed)
        randomised.update(jitter.record())
    world = SimWorld(spec, width, height, opts["fps"], chosen_seed,
                     placement_offset_mm=opts["placement_offset_mm"],
                     camera=CameraMount(tuple(v / 1000.0 for v in mount.position_mm),  # type: ignore[arg-type]
                                        tuple(v / 1000.0 for v in mount.look_at_mm)),  # type: ignore[arg-type]
                     flex_min_vertices=opts["flex_min_vertices"], contact_floor_mass_g=opts["contact_floor_mass_g"],
                     jitter=jitter)
    camera = SimCamera(world, opts["noise"] if opts["noise"].active else None)
    hand = SimHand(world)
    arm = SimArm(world)
    resolved = dict(config)
    resolved.update({"object": spec.name, "seed": world.seed, CAMERA_KEY: mount.as_config(),
                     "randomise": rand.as_config()})
    force = make_force_source(config, hand, pads=SimForce(world))  # the pads unless `force:` says otherwise
    return Cell(name=str(config.get("cell", "sim")), camera=camera, hand=hand, arm=arm,
                clock=SimClock(world), force=force, feeder=SimFeeder(world),
                safe_state=safe, config=resolved, truth=SimTruth(world, randomised), closers=[world.close])
