"""Force sources behind the `ForceSensor` protocol, and how a cell config picks one.

- `CurrentForceEstimator`: the finger force from the Dynamixel Present Current through a
  calibrated tendon-tension model per finger, F = gain * (|I| - offset) once the excess current
  passes a deadband; the calibration (`vfgrasp calibrate force`) also states its uncertainty.
- `TactileGripSensor`: a Tekscan-like grip sensor (the paper's fingertip sensor: linear 0-7 N after
  calibration, ~850 Hz) behind a small `TactileLink` seam; `MockTactileLink` fakes one.
- `make_force_source(config, hand, pads=...)`: the `force:` section of a cell config:

```yaml
force:
  source: current            # pads | current | tactile | none (default: pads when the cell has them)
  calibration: force_cal.yaml   # current: the file `vfgrasp calibrate force` wrote (relative to the cell file)
  # tactile:
  link: mock                 # mock, or module:Class of a TactileLink implementation (the vendor SDK)
  link_args: {}              # keyword arguments for that class
  newtons_per_count: 0.01    # calibration scale (one number, or per finger)
  max_force_n: 7.0           # the sensor's calibrated range; readings saturate there
```
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from drivers.protocols import ForceSensor, Hand
from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.calibration import CurrentCalibration, load_calibration
from vfgrasp_bt.core.errors import CellConfigError, DeviceTimeout, Problem, did_you_mean
from vfgrasp_bt.core.types import FINGERS
from vfgrasp_bt.core.yamlsafe import check_keys

SOURCES = ("pads", "current", "tactile", "none")


class CurrentForceEstimator:
    """ForceSensor from the hand's Present Current per finger (a proxy: the tendon tension, not the
    pad force itself; the calibration maps one to the other for the cell's grasp geometry)."""

    def __init__(self, hand: Hand, calibration: Mapping[str, CurrentCalibration]):
        missing = [f for f in hand.fingers if f not in calibration]
        if missing:
            raise ValueError(f"force calibration has no entry for finger(s) {', '.join(missing)}")
        self.hand = hand
        self.calibration = dict(calibration)
        self.last_uncertainty_n: dict[str, float] = {}

    def read(self) -> dict[str, float]:
        state = self.hand.state()
        out = {}
        for f in self.hand.fingers:
            force = self.calibration[f].force_n(state.fingers[f].current_ma)
            out[f] = force
            self.last_uncertainty_n[f] = self.calibration[f].uncertainty_n(force)
        return out


@dataclass(frozen=True)
class TactileFrame:
    """One frame of a grid pressure sensor: raw counts per sensel (rows x cols)."""

    counts: np.ndarray
    timestamp_s: float


@runtime_checkable
class TactileLink(Protocol):
    """What a tactile-sensor SDK wrapper provides (Tekscan's is a vendor library)."""

    def open(self) -> None: ...

    def latest(self) -> TactileFrame | None:
        """The newest frame, or None before the first one (never blocks)."""
        ...

    def close(self) -> None: ...


Region = tuple[int, int, int, int]  # row0, row1, col0, col1 (half-open)


class TactileGripSensor:
    """ForceSensor over a grip sensor: each finger's force is the sum of the counts in its sensel
    region times its calibration scale, saturating at the sensor's calibrated range."""

    def __init__(self, link: TactileLink, regions: Mapping[str, Region],
                 newtons_per_count: Mapping[str, float], max_force_n: float = 7.0,
                 stale_s: float = 0.1, clock: Callable[[], float] | None = None):
        self.link = link
        self.regions = dict(regions)
        self.scale = dict(newtons_per_count)
        self.max_force_n = float(max_force_n)
        self.stale_s = stale_s
        self.clock = clock
        self.saturated: dict[str, bool] = {}
        self._opened = False

    def read(self) -> dict[str, float]:
        if not self._opened:
            self.link.open()
            self._opened = True
        frame = self.link.latest()
        if frame is None:
            raise DeviceTimeout("tactile", "no frame from the grip sensor yet")
        if self.clock is not None and self.clock() - frame.timestamp_s > self.stale_s:
            raise DeviceTimeout("tactile", f"latest grip-sensor frame is {self.clock() - frame.timestamp_s:.3f} s "
                                           f"old (more than {self.stale_s:g} s)")
        out = {}
        for finger, (r0, r1, c0, c1) in self.regions.items():
            force = float(frame.counts[r0:r1, c0:c1].sum()) * self.scale[finger]
            self.saturated[finger] = force >= self.max_force_n
            out[finger] = min(force, self.max_force_n)
        return out

    def close(self) -> None:
        if self._opened:
            self.link.close()
            self._opened = False


@dataclass
class MockTactileLink:
    """A fake grip sensor: spreads `forces()` (N per finger) over each finger's region as counts
    (8-bit sensels like Tekscan's), with optional seeded noise; `timestamp()` stamps frames."""

    forces: Callable[[], Mapping[str, float]]
    regions: Mapping[str, Region]
    newtons_per_count: float = 0.01
    shape: tuple[int, int] = (16, 8)
    noise_counts: float = 0.0
    seed: int = 0
    timestamp: Callable[[], float] = field(default=lambda: 0.0)
    opened: bool = False

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.seed)

    def open(self) -> None:
        self.opened = True

    def close(self) -> None:
        self.opened = False

    def latest(self) -> TactileFrame | None:
        counts = np.zeros(self.shape)
        for finger, force in self.forces().items():
            r0, r1, c0, c1 = self.regions[finger]
            cells = (r1 - r0) * (c1 - c0)
            counts[r0:r1, c0:c1] = max(0.0, force) / self.newtons_per_count / cells
        if self.noise_counts:
            counts += self._rng.normal(0.0, self.noise_counts, self.shape)
        return TactileFrame(np.clip(np.rint(counts), 0, 255), self.timestamp())


def default_regions(shape: tuple[int, int] = (16, 8)) -> dict[str, Region]:
    """Left finger on the first half of the rows, right on the second."""
    half = shape[0] // 2
    return {"left": (0, half, 0, shape[1]), "right": (half, shape[0], 0, shape[1])}


_FORCE_KEYS = ("source", "calibration", "link", "link_args", "newtons_per_count", "max_force_n",
               "hand_calibration")


def _problem(section: Any, key: str, message: str) -> CellConfigError:
    return CellConfigError(Problem(yamlsafe.loc_of(section, key if key in section else None),
                                   message, key=f"force.{key}"))


def make_force_source(config: Mapping[str, Any], hand: Hand, pads: ForceSensor | None = None
                      ) -> ForceSensor | None:
    """The force source a cell config asks for; `pads` is the cell's own pad sensing (the
    simulated touch sensors), the default when the config has no `force:` section. A tactile
    `link: mock` reads its forces from `pads` (a grip sensor faked over the simulated pads).
    """
    section = config.get("force")
    file = str(config.get("_path", "<cell>"))
    if section is None:
        return pads
    if not isinstance(section, Mapping):
        raise CellConfigError(Problem(yamlsafe.loc_of(config, "force"), "force must be a mapping", key="force"))
    problems = check_keys(section, _FORCE_KEYS, file, "force.")
    if problems:
        raise CellConfigError(problems)
    source = section.get("source", "pads" if pads is not None else "none")
    if source not in SOURCES:
        raise _problem(section, "source", f"force.source must be one of {', '.join(SOURCES)}, got {source!r}"
                                          f"{did_you_mean(str(source), SOURCES)}")
    if source == "none":
        return None
    if source == "pads":
        if pads is None:
            raise _problem(section, "source", "force.source 'pads': this cell has no pad sensors "
                                              "(use current or tactile)")
        return pads
    if source == "current":
        cal = section.get("calibration")
        if not isinstance(cal, str) or not cal:
            raise _problem(section, "calibration", "force.source 'current' needs force.calibration: the file "
                                                   "`vfgrasp calibrate force` wrote")
        path = Path(cal)
        if not path.is_absolute() and file != "<cell>":
            path = Path(file).parent / path
        if not path.exists():
            raise _problem(section, "calibration", f"force.calibration: no such file {path} (run `vfgrasp "
                                                   f"calibrate force --cell {file}` to make it)")
        return CurrentForceEstimator(hand, load_calibration(path))
    return _make_tactile(section, file, pads)


def _make_tactile(section: Mapping[str, Any], file: str, reference: ForceSensor | None) -> ForceSensor:
    link_name = section.get("link", "mock")
    scale_raw = section.get("newtons_per_count", 0.01)
    scales = scale_raw if isinstance(scale_raw, Mapping) else dict.fromkeys(FINGERS, scale_raw)
    for f in FINGERS:
        v = scales.get(f)
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not v > 0:
            raise _problem(section, "newtons_per_count", f"force.newtons_per_count must be a positive number "
                                                         f"(or one per finger), got {v!r} for {f}")
    max_force = section.get("max_force_n", 7.0)
    if not isinstance(max_force, (int, float)) or isinstance(max_force, bool) or not max_force > 0:
        raise _problem(section, "max_force_n", f"force.max_force_n must be a positive number, got {max_force!r}")
    regions = default_regions()
    if link_name == "mock":
        forces = reference.read if reference is not None else (lambda: dict.fromkeys(FINGERS, 0.0))
        link: TactileLink = MockTactileLink(forces, regions, float(scales[FINGERS[0]]))
    else:
        module, _, cls = str(link_name).partition(":")
        if not cls:
            raise _problem(section, "link", f"force.link must be 'mock' or module:Class, got {link_name!r}")
        try:
            link_cls = getattr(importlib.import_module(module), cls)
        except (ImportError, AttributeError) as e:
            raise _problem(section, "link", f"force.link {link_name!r} cannot be loaded: {e}") from None
        args = section.get("link_args", {}) or {}
        link = link_cls(**dict(args))
    return TactileGripSensor(link, regions, {f: float(scales[f]) for f in FINGERS}, float(max_force))


