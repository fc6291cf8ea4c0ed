"""The real cell (`kind: hardware`): each device section of the cell config names its `driver`
(camera: realsense | playback; hand: dynamixel; arm: mg400), plus a monotonic clock and an
operator feeder that asks a person to place the item. `drivers/cells/lab.example.yaml` documents
every key. Parsing checks every key and value and reports all problems with file:line.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from drivers.cell import Cell, SafeState, parse_safe_state
from drivers.dynamixel_hand import DynamixelHand, DynamixelHandSettings, FingerCalibration
from drivers.dynamixel_protocol import MODELS
from drivers.force import make_force_source
from drivers.mg400 import MG400Arm, MG400Settings
from drivers.realsense import ALIGN_MODES, FILTERS, PlaybackCamera, PlaybackSettings, RealSenseCamera, RealSenseSettings
from vfgrasp_bt.core.camera_mount import CONFIG_KEY as CAMERA_KEY
from vfgrasp_bt.core.camera_mount import parse_camera_in_hand
from vfgrasp_bt.core.errors import CellConfigError, Problem
from vfgrasp_bt.core.yamlsafe import Location, check_keys, loc_of

TOP_KEYS = ("kind", "cell", "description", "clock", "camera", "hand", "arm", "feeder", "safe_state", "force",
            CAMERA_KEY)
CAMERA_DRIVERS = ("realsense", "playback")
BAUD_RATES = (57600, 115200, 1000000, 2000000, 3000000, 4000000)


class MonotonicClock:
    """Seconds since the cell was made, from time.monotonic (never jumps with the wall clock)."""

    def __init__(self) -> None:
        self._t0 = time.monotonic()

    def now(self) -> float:
        return time.monotonic() - self._t0


class OperatorFeeder:
    """Asks a person to place (or remove) the item and waits for Enter."""

    def __init__(self, prompt: str = "Place the item in the cell, then press Enter",
                 ask: Callable[[str], str] = input, out: Any = None):
        self.prompt = prompt
        self.ask = ask
        self.out = out or sys.stdout
        self.requests = 0

    def request_object(self) -> None:
        self.requests += 1
        self.ask(f"[operator] {self.prompt}: ")

    def remove_object(self) -> None:
        print("[operator] remove the item from the cell", file=self.out)


@dataclass(frozen=True)
class HardwareConfig:
    """A parsed `kind: hardware` config: settings per device, ready to build drivers from."""

    name: str
    camera: RealSenseSettings | PlaybackSettings
    hand: DynamixelHandSettings
    arm: MG400Settings
    feeder_prompt: str | None
    safe_state: SafeState
    file: str


class _Parser:
    def __init__(self, config: Mapping[str, Any]):
        self.config = config
        self.file = str(config.get("_path", "<cell>"))
        self.problems: list[Problem] = []

    def problem(self, container: Any, key: Any, message: str, path: str) -> None:
        loc = loc_of(container, key) if key is not None else loc_of(container)
        if loc.file == "<memory>":
            loc = Location(self.file)
        self.problems.append(Problem(loc, message, key=path))

    def section(self, key: str, required: bool = True) -> Mapping[str, Any] | None:
        raw = self.config.get(key)
        if raw is None:
            if required:
                self.problem(self.config, None, f"missing section '{key}'", key)
            return None
        if not isinstance(raw, Mapping):
            self.problem(self.config, key, f"'{key}' must be a mapping, got {raw!r}", key)
            return None
        return raw

    def driver_section(self, key: str, driver: str) -> Mapping[str, Any] | None:
        """The required section `key`, when its `driver` is the one this cell drives it with."""
        sec = self.section(key)
        if sec is None:
            return None
        if sec.get("driver") != driver:
            self.problem(sec, "driver" if "driver" in sec else None,
                         f"{key}.driver must be {driver}, got {sec.get('driver')!r}", f"{key}.driver")
            return None
        return sec

    def value(self, sec: Mapping[str, Any], key: str, kind: str, path: str, default: Any) -> Any:
        """Check one value against a settings field's type (as written in its annotation)."""
        if key not in sec:
            return default
        v = sec[key]
        base = kind.replace(" | None", "")
        if v is None and "None" in kind:
            return None
        ok = {"int": isinstance(v, int) and not isinstance(v, bool),
              "float": isinstance(v, (int, float)) and not isinstance(v, bool),
              "bool": isinstance(v, bool), "str": isinstance(v, (str, int)) and not isinstance(v, bool),
              "tuple[str, ...]": isinstance(v, list) and all(isinstance(x, str) for x in v)}.get(base, False)
        if not ok:
            want = {"int": "an integer", "float": "a number", "bool": "true or false", "str": "a string",
                    "tuple[str, ...]": "a list of names"}.get(base, base)
            self.problem(sec, key, f"{path} must be {want}, got {v!r}", path)
            return default
        if base == "float":
            return float(v)
        if base == "str":
            return str(v)
        if base == "tuple[str, ...]":
            return tuple(v)
        return v

    def settings(self, cls: type, sec: Mapping[str, Any], prefix: str, skip: tuple[str, ...] = (),
                 extra: tuple[str, ...] = ("driver",)) -> dict[str, Any]:
        fields = [f for f in dataclasses.fields(cls) if f.name not in (*skip, "name")]
        allowed = tuple(f.name for f in fields) + extra + skip
        self.problems += check_keys(sec, allowed, self.file, f"{prefix}.")
        out = {}
        for f in fields:
            default = f.default if f.default is not dataclasses.MISSING else None
            out[f.name] = self.value(sec, f.name, str(f.type), f"{prefix}.{f.name}", default)
        return out

    def choice(self, sec: Mapping[str, Any], key: str, value: Any, choices: tuple[str, ...] | list[str],
               path: str) -> None:
        if value is not None and value not in choices:
            self.problem(sec, key, f"{path} must be one of {', '.join(choices)}, got {value!r}", path)

    def positive(self, sec: Mapping[str, Any], values: Mapping[str, Any], keys: tuple[str, ...],
                 prefix: str) -> None:
        for k in keys:
            v = values.get(k)
            if isinstance(v, (int, float)) and v <= 0:
                self.problem(sec, k, f"{prefix}.{k} must be positive, got {v!r}", f"{prefix}.{k}")

    def path(self, value: str | None) -> str | None:
        """Paths in a cell config are relative to the config file."""
        if value is None or Path(value).is_absolute() or self.file == "<cell>":
            return value
        return str(Path(self.file).parent / value)

    def camera(self) -> RealSenseSettings | PlaybackSettings | None:
        sec = self.section("camera")
        if sec is None:
            return None
        driver = sec.get("driver")
        self.choice(sec, "driver", driver, CAMERA_DRIVERS, "camera.driver")
        if driver not in CAMERA_DRIVERS:
            if driver is None:
                self.problem(sec, None, "camera.driver is missing (realsense or playback)", "camera.driver")
            return None
        cls = RealSenseSettings if driver == "realsense" else PlaybackSettings
        v = self.settings(cls, sec, "camera")
        self.choice(sec, "align", v["align"], ALIGN_MODES, "camera.align")
        for f in v["filters"] or ():
            if f not in FILTERS:
                self.problem(sec, "filters", f"camera.filters: unknown filter {f!r} (known: {', '.join(FILTERS)})",
                             "camera.filters")
        if driver == "realsense":
            self.positive(sec, v, ("width", "height", "fps", "exposure_us"), "camera")
            if v["record_to"] is not None and not str(v["record_to"]).endswith(".db3"):
                self.problem(sec, "record_to", "camera.record_to must end in .db3 (librealsense 2.59 "
                             "records only .db3)", "camera.record_to")
            v["record_to"] = self.path(v["record_to"])
        else:
            if v["path"] is None:
                self.problem(sec, None, "camera.path is missing (the recording to play)", "camera.path")
                return None
            v["path"] = self.path(v["path"])
        return cls(**v)

    def hand(self) -> DynamixelHandSettings | None:
        sec = self.driver_section("hand", "dynamixel")
        if sec is None:
            return None
        v = self.settings(DynamixelHandSettings, sec, "hand", skip=("fingers",))
        self.choice(sec, "model", v["model"], list(MODELS), "hand.model")
        self.choice(sec, "operating_mode", v["operating_mode"], ("current_based_position", "position"),
                    "hand.operating_mode")
        if v["baud"] not in BAUD_RATES:
            self.problem(sec, "baud", f"hand.baud must be one of {', '.join(map(str, BAUD_RATES))}, "
                         f"got {v['baud']!r}", "hand.baud")
        self.positive(sec, v, ("current_limit_ma", "default_current_ma", "temperature_guard_c"), "hand")
        if v["port"] is None:
            self.problem(sec, None, "hand.port is missing (e.g. /dev/ttyUSB0)", "hand.port")
        fingers = sec.get("fingers")
        cal: dict[str, FingerCalibration] = {}
        if not isinstance(fingers, Mapping) or set(fingers) != {"left", "right"}:
            self.problem(sec, "fingers" if "fingers" in sec else None,
                         "hand.fingers must map 'left' and 'right' to {id, open_counts, closed_counts}",
                         "hand.fingers")
        else:
            for name, f in fingers.items():
                p = f"hand.fingers.{name}"
                if not isinstance(f, Mapping) or "id" not in f:
                    self.problem(fingers, name, f"{p} must be a mapping with an 'id'", p)
                    continue
                self.problems += check_keys(f, ("id", "open_counts", "closed_counts"), self.file, f"{p}.")
                sid = self.value(f, "id", "int", f"{p}.id", 0)
                if not 0 <= sid <= 252:
                    self.problem(f, "id", f"{p}.id must be 0-252, got {sid}", f"{p}.id")
                opened = self.value(f, "open_counts", "int", f"{p}.open_counts", 205)
                closed = self.value(f, "closed_counts", "int", f"{p}.closed_counts", 3071)
                if opened == closed:
                    self.problem(f, "closed_counts", f"{p}: open_counts and closed_counts must differ", p)
                cal[name] = FingerCalibration(sid, opened, closed)
            ids = [c.servo_id for c in cal.values()]
            if len(ids) == 2 and ids[0] == ids[1]:
                self.problem(fingers, "right", f"hand.fingers: both fingers use Dynamixel id {ids[0]}",
                             "hand.fingers")
        if not cal or v["port"] is None or len(cal) != 2:
            return None
        return DynamixelHandSettings(fingers=cal, **v)

    def arm(self) -> MG400Settings | None:
        sec = self.driver_section("arm", "mg400")
        if sec is None:
            return None
        v = self.settings(MG400Settings, sec, "arm")
        if isinstance(v["speed_factor"], int) and not 1 <= v["speed_factor"] <= 100:
            self.problem(sec, "speed_factor", f"arm.speed_factor must be 1-100 %, got {v['speed_factor']}",
                         "arm.speed_factor")
        if not 0.0 <= v["payload_kg"] <= 0.5:
            self.problem(sec, "payload_kg", f"arm.payload_kg must be 0-0.5 kg, got {v['payload_kg']}",
                         "arm.payload_kg")
        self.positive(sec, v, ("max_linear_speed_mm_s", "max_linear_accel_mm_s2", "reply_timeout_s",
                               "feedback_timeout_s", "connect_timeout_s", "arrival_tolerance_mm"), "arm")
        return MG400Settings(**v)

    def feeder(self) -> str | None:
        sec = self.section("feeder", required=False)
        if sec is None:
            return "Place the item in the cell, then press Enter"
        self.problems += check_keys(sec, ("driver", "prompt"), self.file, "feeder.")
        self.choice(sec, "driver", sec.get("driver", "operator"), ("operator", "none"), "feeder.driver")
        if sec.get("driver", "operator") == "none":
            return None
        return self.value(sec, "prompt", "str", "feeder.prompt", "Place the item in the cell, then press Enter")


def parse_hardware_config(config: Mapping[str, Any]) -> HardwareConfig:
    """Check a `kind: hardware` config; raises CellConfigError listing every problem."""
    p = _Parser(config)
    p.problems += check_keys(config, TOP_KEYS, p.file)
    clock = config.get("clock", "monotonic")
    if clock != "monotonic":
        p.problem(config, "clock", f"clock must be monotonic, got {clock!r}", "clock")
    camera, hand, arm, prompt = p.camera(), p.hand(), p.arm(), p.feeder()
    if CAMERA_KEY in config:
        _, why = parse_camera_in_hand(config[CAMERA_KEY])
        if why is not None:
            p.problem(config, CAMERA_KEY, why, CAMERA_KEY)
    try:
        safe = parse_safe_state(config)  # type: ignore[arg-type]
    except CellConfigError as e:
        p.problems += e.problems
        safe = SafeState()
    if p.problems:
        raise CellConfigError(p.problems)
    assert camera is not None and hand is not None and arm is not None
    return HardwareConfig(str(config.get("cell", "hardware")), camera, hand, arm, prompt, safe, p.file)


def make_camera(settings: RealSenseSettings | PlaybackSettings) -> RealSenseCamera | PlaybackCamera:
    if isinstance(settings, PlaybackSettings):
        return PlaybackCamera(settings)
    return RealSenseCamera(settings)


def make_hardware_cell(config: Mapping[str, Any]) -> Cell:
    """Build (not connect) the real cell; `Cell.connect()` then talks to the devices."""
    hw = parse_hardware_config(config)
    clock = MonotonicClock()
    feeder = OperatorFeeder(hw.feeder_prompt) if hw.feeder_prompt else None
    hand = DynamixelHand(hw.hand, clock)
    force = make_force_source(config, hand)  # force: {source: current|tactile, ...}; none by default
    return Cell(hw.name, make_camera(hw.camera), hand, MG400Arm(hw.arm, clock),
                clock, force, feeder, hw.safe_state, dict(config))
