"""Calibration values of the hand and its force sources, and their files.

- `CurrentCalibration` (`vfgrasp calibrate force`): one finger's Present Current -> force model.
- `HandCalibration` (`vfgrasp calibrate hand`): the hand's own stiffness and fingertip travel.
- `hand_calibration_for(config)` / `travel_mm_per_closure_for(config)`: a cell's hand calibration,
  read from the file its config names (or `calibration/<cell>.hand.yaml` beside the cell file).

Every mistake in a file is a CellConfigError with file:line:column.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vfgrasp_bt.core import yamlsafe
from vfgrasp_bt.core.errors import CellConfigError, FileProblem, Problem, did_you_mean
from vfgrasp_bt.core.types import FINGERS
from vfgrasp_bt.core.yamlsafe import check_keys

CALIBRATION_FORMAT = 1


@dataclass(frozen=True)
class CurrentCalibration:
    """One finger's current -> force model and how well it fits.

    force = gain * (|I| - offset) when |I| - offset > deadband, else 0. `sigma_n` is the rms
    residual of the calibration fit, `relative_sigma` the share of the force that varies beyond it
    (tendon friction hysteresis): the stated uncertainty is sigma_n + relative_sigma * force.
    """

    gain_n_per_ma: float
    offset_ma: float
    deadband_ma: float = 0.0
    sigma_n: float = 0.0
    relative_sigma: float = 0.0
    points: int = 0
    range_ma: tuple[float, float] = (0.0, 0.0)

    def force_n(self, current_ma: float) -> float:
        excess = abs(current_ma) - self.offset_ma
        if excess <= self.deadband_ma:
            return 0.0
        return self.gain_n_per_ma * excess

    def uncertainty_n(self, force_n: float) -> float:
        return self.sigma_n + self.relative_sigma * abs(force_n)


def fit_current_calibration(current_ma: Sequence[float], force_n: Sequence[float],
                            contact_n: float = 0.2) -> CurrentCalibration:
    """Least squares F = g (I - I0) over the samples in contact (force above `contact_n`).

    The deadband is the current step the residual cannot resolve (sigma / gain); the relative
    uncertainty is the rms of the residual relative to the force at the high half of the range.
    """
    i = np.abs(np.asarray(current_ma, dtype=float))
    f = np.asarray(force_n, dtype=float)
    if i.shape != f.shape:
        raise ValueError(f"current and force series differ in length ({i.size} and {f.size})")
    keep = f > contact_n
    if int(keep.sum()) < 3:
        raise ValueError(f"calibration needs at least 3 samples with force above {contact_n:g} N, "
                         f"got {int(keep.sum())}")
    i, f = i[keep], f[keep]
    if float(i.max() - i.min()) <= 0:
        raise ValueError("calibration samples all have the same current: vary the squeeze")
    gain, intercept = np.polyfit(i, f, 1)
    if gain <= 0:
        raise ValueError(f"force does not rise with current (slope {gain:.3g} N/mA): check the reference "
                         "sensor and the finger direction")
    res = f - (gain * i + intercept)
    sigma = float(np.sqrt(np.mean(res ** 2)))
    high = f >= np.median(f)
    rel = float(np.sqrt(np.mean((res[high] / f[high]) ** 2)))
    return CurrentCalibration(float(gain), float(-intercept / gain), sigma / float(gain), sigma,
                              max(0.0, rel - sigma / float(np.mean(f[high]))), int(i.size),
                              (float(i.min()), float(i.max())))


def calibration_to_yaml(calibration: Mapping[str, CurrentCalibration], reference: str, note: str = "") -> str:
    lines = [f"force_calibration: {CALIBRATION_FORMAT}", "source: current", f"reference: {reference}"]
    if note:
        lines.append(f"note: {note!r}".replace("'", '"'))
    lines.append("fingers:")
    for finger, c in calibration.items():
        lines.append(f"  {finger}:")
        lines += [f"    gain_n_per_ma: {c.gain_n_per_ma:.6g}", f"    offset_ma: {c.offset_ma:.6g}",
                  f"    deadband_ma: {c.deadband_ma:.6g}", f"    sigma_n: {c.sigma_n:.6g}",
                  f"    relative_sigma: {c.relative_sigma:.6g}", f"    points: {c.points}",
                  f"    range_ma: [{c.range_ma[0]:.6g}, {c.range_ma[1]:.6g}]"]
    return "\n".join(lines) + "\n"


_CAL_TOP = ("force_calibration", "source", "reference", "note", "fingers")


_CAL_FINGER = ("gain_n_per_ma", "offset_ma", "deadband_ma", "sigma_n", "relative_sigma", "points", "range_ma")


def _load_versioned(path: str | Path, format_key: str, version: int, keys: tuple[str, ...], what: str
                    ) -> tuple[yamlsafe.LocDict, str, list[Problem]]:
    """A calibration file's mapping, with the problems of its keys and format version so far."""
    try:
        data = yamlsafe.load_file(path)
    except FileProblem as e:
        raise CellConfigError(e.problems) from None
    file = str(path)
    if not isinstance(data, yamlsafe.LocDict):
        raise CellConfigError.at(file, f"a {what} file must be a mapping")
    problems = check_keys(data, keys, file)
    if data.get(format_key) != version:
        problems.append(Problem(yamlsafe.loc_of(data, format_key),
                                f"{format_key} must be {version} (the format version), "
                                f"got {data.get(format_key)!r}", key=format_key))
    return data, file, problems


def load_calibration(path: str | Path) -> dict[str, CurrentCalibration]:
    """Read a calibration file; every mistake is a CellConfigError with file:line:column."""
    data, file, problems = _load_versioned(path, "force_calibration", CALIBRATION_FORMAT, _CAL_TOP,
                                           "force calibration")
    fingers = data.get("fingers")
    out: dict[str, CurrentCalibration] = {}
    if not isinstance(fingers, Mapping):
        problems.append(Problem(yamlsafe.loc_of(data, "fingers"), "fingers must map each finger to its model",
                                key="fingers"))
    else:
        for finger, body in fingers.items():
            key = f"fingers.{finger}"
            if finger not in FINGERS:
                problems.append(Problem(fingers.key_loc(finger), f"unknown finger '{finger}'"
                                        f"{did_you_mean(str(finger), FINGERS)}", key=key))
                continue
            if not isinstance(body, Mapping):
                problems.append(Problem(yamlsafe.loc_of(fingers, finger), f"{key} must be a mapping", key=key))
                continue
            problems += check_keys(body, _CAL_FINGER, file, f"{key}.")
            values: dict[str, Any] = {}
            for name in ("gain_n_per_ma", "offset_ma", "deadband_ma", "sigma_n", "relative_sigma"):
                if name not in body:
                    if name in ("gain_n_per_ma", "offset_ma"):
                        problems.append(Problem(yamlsafe.loc_of(body), f"{key}: missing '{name}'",
                                                key=f"{key}.{name}"))
                    continue
                v = body[name]
                ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                if not ok or (name == "gain_n_per_ma" and v <= 0) or (name != "offset_ma" and v < 0):
                    want = "a positive number" if name == "gain_n_per_ma" else "a number >= 0"
                    problems.append(Problem(yamlsafe.loc_of(body, name), f"{key}.{name} must be {want}, "
                                            f"got {v!r}", key=f"{key}.{name}"))
                    continue
                values[name] = float(v)
            if "points" in body and isinstance(body["points"], int):
                values["points"] = body["points"]
            rng = body.get("range_ma")
            if isinstance(rng, list) and len(rng) == 2:
                values["range_ma"] = (float(rng[0]), float(rng[1]))
            if "gain_n_per_ma" in values and "offset_ma" in values:
                out[str(finger)] = CurrentCalibration(**values)
        for finger in FINGERS:
            if finger not in fingers:
                problems.append(Problem(yamlsafe.loc_of(data, "fingers"), f"fingers: missing '{finger}'",
                                        key=f"fingers.{finger}"))
    if problems:
        raise CellConfigError(problems)
    return out


HAND_CALIBRATION_FORMAT = 1


@dataclass(frozen=True)
class HandCalibration:
    """The hand's own stiffness, measured by closing on rigid items (`vfgrasp calibrate hand`).

    - `servo_n_per_closure`: pad force per unit of *commanded* closure of one finger once the pads
      press a rigid item: the force servo's plant gain (set by the position servo's stiffness
      and the current limit, not by the object).
    - `hand_n_per_closure`: pad force per unit of *measured* closure summed over both fingers on a
      rigid item: the fingers' own compliance (joint springs, the underactuated links wrapping),
      which sits in series with the object's during a stiffness probe. 0 means no measurable
      compliance (a rigid hand: no correction).
    - `spread`: max/min - 1 of `hand_n_per_closure` over the calibration trials: how far the
      series correction can be trusted (an object is only softer than the hand when its
      measured compliance exceeds the hand's by more than this share).
    - `window_n`: the pad-force range (N per finger) the slopes were fitted in (the probe's).
    - `travel_mm_per_closure`: fingertip travel (mm) per unit closure of one finger, measured in the
      image while the fingers close freely; None when the file does not hold it (an optional key of
      format 1: files written before it still load, and the behaviours use their default and say so).
    """

    servo_n_per_closure: float
    hand_n_per_closure: float
    spread: float
    window_n: tuple[float, float]
    trials: int = 1
    items: tuple[str, ...] = ()
    travel_mm_per_closure: float | None = None

    @property
    def hand_compliance_per_n(self) -> float:
        """Measured closure (summed) per newton of pad force due to the hand itself."""
        return 1.0 / self.hand_n_per_closure if self.hand_n_per_closure > 0 else 0.0


def hand_calibration_to_yaml(cal: HandCalibration, note: str = "") -> str:
    lines = [f"hand_calibration: {HAND_CALIBRATION_FORMAT}"]
    if note:
        lines.append(f"note: {note!r}".replace("'", '"'))
    lines += [f"servo_n_per_closure: {cal.servo_n_per_closure:.6g}",
              f"hand_n_per_closure: {cal.hand_n_per_closure:.6g}", f"spread: {cal.spread:.6g}",
              f"window_n: [{cal.window_n[0]:.6g}, {cal.window_n[1]:.6g}]", f"trials: {cal.trials}",
              f"items: [{', '.join(cal.items)}]"]
    if cal.travel_mm_per_closure is not None:
        lines.append(f"travel_mm_per_closure: {cal.travel_mm_per_closure:.6g}")
    return "\n".join(lines) + "\n"


_HAND_KEYS = ("hand_calibration", "note", "servo_n_per_closure", "hand_n_per_closure", "spread", "window_n",
              "trials", "items", "travel_mm_per_closure")


def load_hand_calibration(path: str | Path) -> HandCalibration:
    """Read a hand calibration file; every mistake is a CellConfigError with file:line:column."""
    data, _file, problems = _load_versioned(path, "hand_calibration", HAND_CALIBRATION_FORMAT, _HAND_KEYS,
                                            "hand calibration")
    values: dict[str, float] = {}
    for name in ("servo_n_per_closure", "hand_n_per_closure", "spread"):
        v = data.get(name)
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0
        if not ok or (name == "servo_n_per_closure" and v <= 0):
            want = "a positive number" if name == "servo_n_per_closure" else "a number >= 0"
            problems.append(Problem(yamlsafe.loc_of(data, name if name in data else None),
                                    f"{name} must be {want}, got {v!r}", key=name))
        else:
            values[name] = float(v)
    window = data.get("window_n", [0.0, 0.0])
    if not (isinstance(window, list) and len(window) == 2
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in window)):
        problems.append(Problem(yamlsafe.loc_of(data, "window_n" if "window_n" in data else None),
                                f"window_n must be [low, high] in N, got {window!r}", key="window_n"))
        window = [0.0, 0.0]
    travel = data.get("travel_mm_per_closure")
    if travel is not None and not (isinstance(travel, (int, float)) and not isinstance(travel, bool)
                                   and math.isfinite(travel) and travel > 0):
        problems.append(Problem(yamlsafe.loc_of(data, "travel_mm_per_closure"),
                                f"travel_mm_per_closure must be a positive number (mm), got {travel!r}",
                                key="travel_mm_per_closure"))
    if problems:
        raise CellConfigError(problems)
    return HandCalibration(values["servo_n_per_closure"], values["hand_n_per_closure"], values["spread"],
                           (float(window[0]), float(window[1])), int(data.get("trials", 1) or 1),
                           tuple(str(x) for x in (data.get("items") or [])),
                           None if travel is None else float(travel))


def hand_calibration_path(config: Mapping[str, Any]) -> Path | None:
    """Where a cell's hand calibration lives: `calibration/<cell>.hand.yaml` beside the cell file
    (written by `vfgrasp calibrate hand`), or `force.hand_calibration` when the config names one."""
    section = config.get("force")
    file = config.get("_path")
    if isinstance(section, Mapping) and isinstance(section.get("hand_calibration"), str):
        path = Path(section["hand_calibration"])
        if not path.is_absolute() and file:
            path = Path(str(file)).parent / path
        return path
    if not file:
        return None
    cell = str(config.get("cell") or Path(str(file)).stem)
    return Path(str(file)).parent / "calibration" / f"{cell}.hand.yaml"


_HAND_CACHE: dict[tuple[str, float], HandCalibration] = {}


DEFAULT_TRAVEL_MM_PER_CLOSURE = 60.0
"""Fingertip travel per unit closure used only when neither a parameter nor the cell's hand
calibration gives one (an early guess for the sim's T-42-like finger; `vfgrasp calibrate hand`
measures it)."""


TRAVEL_FALLBACK = f"default {DEFAULT_TRAVEL_MM_PER_CLOSURE:g} mm (run `vfgrasp calibrate hand`)"


def travel_mm_per_closure_for(config: Mapping[str, Any], given_mm: float = 0.0) -> tuple[float, str]:
    """Fingertip travel per unit closure and where it came from: `given_mm` when positive (a
    behaviour's parameter), else the cell's hand calibration, else the stated default."""
    if given_mm > 0:
        return float(given_mm), "parameter"
    cal = hand_calibration_for(config)
    if cal is not None and cal.travel_mm_per_closure:
        return float(cal.travel_mm_per_closure), "hand calibration"
    return DEFAULT_TRAVEL_MM_PER_CLOSURE, TRAVEL_FALLBACK


def hand_calibration_for(config: Mapping[str, Any]) -> HandCalibration | None:
    """The cell's hand calibration, or None when it has not been calibrated (cached per file)."""
    path = hand_calibration_path(config)
    if path is None or not path.exists():
        return None
    key = (str(path), path.stat().st_mtime)
    if key not in _HAND_CACHE:
        _HAND_CACHE[key] = load_hand_calibration(path)
    return _HAND_CACHE[key]
