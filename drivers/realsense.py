"""Intel RealSense D405 through pyrealsense2: a live camera by serial number, playback of
recordings, and recording any sequence of `Frame`s to `.db3` (facts: docs/hardware.md §4).

The depth scale is always read from the device (the D405 uses 1e-4 m, other models 1e-3 m);
intrinsics come from the colour stream profile; depth is aligned to colour when the two streams'
geometry differs (`align: auto`). Optional librealsense filters run on depth before alignment.
Playback opens the file as a device (`context.load_device`) and feeds its sensors into a syncer,
so that as-fast-as-possible playback loses no frame (the pipeline drops the first ones).
"""

from __future__ import annotations

import itertools
import logging
import os
import threading
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vfgrasp_bt.core.errors import ConnectionLost, DependencyNotInstalled, DeviceError, DeviceTimeout
from vfgrasp_bt.core.types import Frame, Intrinsics

log = logging.getLogger(__name__)

FILTERS = ("spatial", "temporal", "hole_filling")
ALIGN_MODES = ("auto", "always", "never")


def import_rs() -> Any:
    try:
        import pyrealsense2 as rs
    except ImportError as e:
        hint = " (Debian: apt-get install libusb-1.0-0 libudev1)" if "lib" in str(e) else ""
        raise DependencyNotInstalled(
            f"the RealSense camera needs pyrealsense2, in the lab extra: pip install 'vfgrasp-bt[lab]'{hint} "
            f"({e})") from None
    return rs


@dataclass(frozen=True)
class RealSenseSettings:
    """A live camera. `serial` None takes the only connected device."""

    serial: str | None = None
    width: int = 848
    height: int = 480
    fps: int = 30
    exposure_us: float | None = None
    gain: float | None = None
    align: str = "auto"
    filters: tuple[str, ...] = ()
    record_to: str | None = None
    name: str = "camera"


@dataclass(frozen=True)
class PlaybackSettings:
    """A recording (`.db3`, or `.bag` where librealsense reads it)."""

    path: str
    real_time: bool = False
    align: str = "auto"
    filters: tuple[str, ...] = ()
    name: str = "camera"


def to_intrinsics(i: Any) -> Intrinsics:
    return Intrinsics(int(i.width), int(i.height), float(i.fx), float(i.fy), float(i.ppx), float(i.ppy),
                      tuple(float(c) for c in i.coeffs))


def _same_geometry(rs: Any, depth_profile: Any, color_profile: Any) -> bool:
    a = depth_profile.as_video_stream_profile().get_intrinsics()
    b = color_profile.as_video_stream_profile().get_intrinsics()
    if to_intrinsics(a) != to_intrinsics(b):
        return False
    try:
        e = depth_profile.get_extrinsics_to(color_profile)
    except RuntimeError:
        return False
    return np.allclose(e.rotation, np.eye(3).ravel(), atol=1e-6) and np.allclose(e.translation, 0, atol=1e-6)


class _Converter:
    """librealsense framesets -> `Frame`: filters, alignment, BGR, copies out of SDK memory."""

    def __init__(self, rs: Any, align: bool, filters: tuple[str, ...], depth_scale_m: float):
        self.rs = rs
        self.align = rs.align(rs.stream.color) if align else None
        makers = {"spatial": rs.spatial_filter, "temporal": rs.temporal_filter,
                  "hole_filling": rs.hole_filling_filter}
        self.filters = [makers[f]() for f in filters]
        self.depth_scale_m = depth_scale_m
        self.intrinsics: Intrinsics | None = None

    def convert(self, depth: Any, color: Any) -> Frame:
        for f in self.filters:
            depth = f.process(depth)
        return self._frame(depth.as_depth_frame(), color)

    def convert_set(self, frameset: Any) -> Frame | None:
        """None when the set lacks depth or colour. Filters and align accept a whole frameset."""
        fs = frameset.as_frameset()
        if not fs.get_depth_frame() or not fs.get_color_frame():
            return None
        frame = fs
        for f in self.filters:
            frame = f.process(frame)
        if self.align is not None:
            frame = self.align.process(frame.as_frameset())
        fs = frame.as_frameset()
        return self._frame(fs.get_depth_frame(), fs.get_color_frame())

    def _frame(self, depth: Any, color: Any) -> Frame:
        rs = self.rs
        profile = color.get_profile().as_video_stream_profile()
        self.intrinsics = to_intrinsics(profile.get_intrinsics())
        img = np.asanyarray(color.get_data())
        fmt = profile.format()
        if fmt == rs.format.rgb8:
            img = img[..., ::-1]
        elif fmt != rs.format.bgr8:
            raise DeviceError("camera", f"colour format {fmt} is not supported (use bgr8 or rgb8)")
        return Frame(color_bgr=np.ascontiguousarray(img).copy(),
                     depth=np.asanyarray(depth.get_data()).astype(np.uint16, copy=True),
                     depth_scale_m=self.depth_scale_m, intrinsics=self.intrinsics,
                     timestamp_s=color.get_timestamp() / 1000.0, index=int(color.get_frame_number()))


class _StreamCamera:
    """What both cameras share: intrinsics come from the stream profile once started."""

    device: str
    _intrinsics: Intrinsics | None

    @property
    def intrinsics(self) -> Intrinsics:
        if self._intrinsics is None:
            raise DeviceError(self.device, "intrinsics are known once start() has run")
        return self._intrinsics


class RealSenseCamera(_StreamCamera):
    """A live D405 (or any D400) by serial number; `record_to` also records the session (.db3)."""

    def __init__(self, settings: RealSenseSettings):
        self.settings = settings
        self.device = f"{settings.name} (RealSense {settings.serial or 'first device'})"
        self._pipe: Any = None
        self._conv: _Converter | None = None
        self._intrinsics: Intrinsics | None = None


    def start(self) -> None:
        if self._pipe is not None:
            return
        rs = import_rs()
        s = self.settings
        serials = [d.get_info(rs.camera_info.serial_number) for d in rs.context().query_devices()]
        if (s.serial is not None and s.serial not in serials) or not serials:
            found = ", ".join(serials) if serials else "none"
            raise ConnectionLost(self.device, f"no RealSense device with serial {s.serial or '(any)'} "
                                 f"is connected (found: {found}); check the USB 3 cable")
        cfg = rs.config()
        cfg.enable_device(s.serial or serials[0])
        cfg.enable_stream(rs.stream.depth, s.width, s.height, rs.format.z16, s.fps)
        cfg.enable_stream(rs.stream.color, s.width, s.height, rs.format.bgr8, s.fps)
        if s.record_to:
            cfg.enable_record_to_file(s.record_to)
        pipe = rs.pipeline()
        try:
            profile = pipe.start(cfg)
        except RuntimeError as e:
            raise ConnectionLost(self.device, f"cannot start {s.width}x{s.height} at {s.fps} fps: {e}") from None
        dev = profile.get_device()
        for sensor in dev.query_sensors():
            if s.exposure_us is not None and sensor.supports(rs.option.exposure):
                sensor.set_option(rs.option.enable_auto_exposure, 0)
                sensor.set_option(rs.option.exposure, float(s.exposure_us))
            if s.gain is not None and sensor.supports(rs.option.gain):
                sensor.set_option(rs.option.gain, float(s.gain))
        depth_p = profile.get_stream(rs.stream.depth)
        color_p = profile.get_stream(rs.stream.color)
        align = s.align == "always" or (s.align == "auto" and not _same_geometry(rs, depth_p, color_p))
        self._conv = _Converter(rs, align, s.filters, dev.first_depth_sensor().get_depth_scale())
        self._intrinsics = to_intrinsics(color_p.as_video_stream_profile().get_intrinsics())
        self._pipe = pipe

    def read(self, timeout_s: float) -> Frame:
        if self._pipe is None or self._conv is None:
            raise DeviceError(self.device, "read() before start()")
        try:
            ok, frames = self._pipe.try_wait_for_frames(max(1, int(timeout_s * 1000)))
        except RuntimeError as e:
            raise ConnectionLost(self.device, f"frame wait failed: {e}") from None
        if not ok:
            raise DeviceTimeout(self.device, f"no frame within {timeout_s:g} s")
        frame = self._conv.convert_set(frames)
        if frame is None:
            raise DeviceTimeout(self.device, "an incomplete frameset (depth or colour missing)")
        return frame

    def stop(self) -> None:
        if self._pipe is not None:
            try:
                self._pipe.stop()
            finally:
                self._pipe = None


class PlaybackCamera(_StreamCamera):
    """Frames from a recording, as fast as read (default) or in real time."""

    def __init__(self, settings: PlaybackSettings):
        self.settings = settings
        self.device = f"{settings.name} (playback {settings.path})"
        self.frames_read = 0
        self._dev: Any = None
        self._sensors: list[Any] = []
        self._sync: Any = None
        self._conv: _Converter | None = None
        self._intrinsics: Intrinsics | None = None
        self._pending: dict[str, Any] = {}


    def start(self) -> None:
        if self._dev is not None:
            return
        rs = import_rs()
        path = Path(self.settings.path)
        if not path.is_file():
            raise ConnectionLost(self.device, "recording not found")
        try:
            dev = rs.context().load_device(str(path))
        except RuntimeError as e:
            raise ConnectionLost(self.device, f"librealsense cannot read this recording: {e}") from None
        playback = dev.as_playback()
        playback.set_real_time(self.settings.real_time)
        profiles = {}
        for sensor in dev.query_sensors():
            for p in sensor.get_stream_profiles():
                if p.stream_type() in (rs.stream.depth, rs.stream.color) and p.stream_type() not in profiles:
                    profiles[p.stream_type()] = (sensor, p)
        if set(profiles) != {rs.stream.depth, rs.stream.color}:
            raise DeviceError(self.device, "the recording needs both a depth and a colour stream, found "
                              + ", ".join(str(k) for k in profiles))
        (ds, dp), (cs, cp) = profiles[rs.stream.depth], profiles[rs.stream.color]
        s = self.settings
        align = s.align == "always" or (s.align == "auto" and not _same_geometry(rs, dp, cp))
        self._conv = _Converter(rs, align, s.filters, dev.first_depth_sensor().get_depth_scale())
        self._intrinsics = to_intrinsics(cp.as_video_stream_profile().get_intrinsics())
        self._sync = rs.syncer(1)
        by_sensor: dict[int, tuple[Any, list[Any]]] = {}
        for sensor, p in ((ds, dp), (cs, cp)):
            by_sensor.setdefault(id(sensor), (sensor, []))[1].append(p)
        self._sensors = [sensor for sensor, _ in by_sensor.values()]
        for sensor, plist in by_sensor.values():
            sensor.open(plist if len(plist) > 1 else plist[0])
        for sensor in self._sensors:
            sensor.start(self._sync)
        self._dev, self._pending = dev, {}

    def read(self, timeout_s: float) -> Frame:
        if self._dev is None or self._conv is None:
            raise DeviceError(self.device, "read() before start()")
        rs = import_rs()
        while True:
            ok, frames = self._sync.try_wait_for_frames(max(1, int(timeout_s * 1000)))
            if not ok:
                status = self._dev.as_playback().current_status()
                if status == rs.playback_status.stopped:
                    raise DeviceTimeout(self.device, f"the recording ended after {self.frames_read} frames")
                raise DeviceTimeout(self.device, f"no frame within {timeout_s:g} s")
            frame = self._conv.convert_set(frames)
            if frame is None:
                frame = self._pair(frames)
            if frame is not None:
                self.frames_read += 1
                return frame

    def _pair(self, frames: Any) -> Frame | None:
        """The syncer can deliver depth and colour of one instant separately: pair them by number."""
        if self._conv is None or self._conv.align is not None:
            return None
        for f in frames.as_frameset():
            kind = "depth" if f.is_depth_frame() else "color"
            f.keep()
            self._pending[kind] = f
        d, c = self._pending.get("depth"), self._pending.get("color")
        if d is not None and c is not None and d.get_frame_number() == c.get_frame_number():
            self._pending = {}
            return self._conv.convert(d, c)
        return None

    def pause(self) -> None:
        if self._dev is not None:
            self._dev.as_playback().pause()

    def resume(self) -> None:
        if self._dev is not None:
            self._dev.as_playback().resume()

    def stop(self) -> None:
        # As-fast-as-possible playback blocks while the syncer is full, and stopping a sensor waits
        # for that delivery: keep draining the syncer until the sensors have stopped.
        done = threading.Event()
        sync = self._sync

        def drain() -> None:
            while not done.is_set() and sync is not None:
                sync.poll_for_frames()
                done.wait(0.001)
        drainer = threading.Thread(target=drain, name="playback-drain", daemon=True)
        drainer.start()
        if self._dev is not None:
            self._dev.as_playback().resume()  # stopping a paused playback waits for a long timeout
        for sensor in self._sensors:
            for step in (sensor.stop, sensor.close):
                try:
                    step()
                except RuntimeError as e:
                    log.debug("%s: %s", self.device, e)
        done.set()
        drainer.join()
        self._sensors, self._dev, self._sync, self._pending = [], None, None, {}


def record_frames(frames: Iterable[Frame], path: str | os.PathLike[str], fps: int = 30, compress: bool = True) -> int:
    """Record `Frame`s (colour, depth, intrinsics, depth scale) to a `.db3` through a software
    device and `rs.recorder`; returns how many were written. Any frame source becomes a recording.
    `compress`: librealsense's frame compression (a far smaller file; its playback then spends time
    decompressing every frame, which a live camera does not: record uncompressed to time a cycle).
    """
    rs = import_rs()
    out = Path(path)
    if out.suffix != ".db3":
        raise ValueError(f"{out}: librealsense 2.59 records only .db3 files")
    if out.exists():
        out.unlink()
    it = iter(frames)
    first = next(it, None)
    if first is None:
        raise ValueError("no frames to record")
    h, w = first.shape
    dev = rs.software_device()
    ds, cs = dev.add_sensor("Depth"), dev.add_sensor("Color")
    intr = rs.intrinsics()
    i = first.intrinsics
    intr.width, intr.height, intr.fx, intr.fy, intr.ppx, intr.ppy = w, h, i.fx, i.fy, i.ppx, i.ppy
    intr.model, intr.coeffs = rs.distortion.brown_conrady, list(i.coeffs)

    def stream(kind: Any, uid: int, bpp: int, fmt: Any) -> Any:
        vs = rs.video_stream()
        vs.type, vs.index, vs.uid, vs.width, vs.height = kind, 0, uid, w, h
        vs.fps, vs.bpp, vs.fmt, vs.intrinsics = fps, bpp, fmt, intr
        return vs

    dp = ds.add_video_stream(stream(rs.stream.depth, 0, 2, rs.format.z16)).as_video_stream_profile()
    cp = cs.add_video_stream(stream(rs.stream.color, 1, 3, rs.format.bgr8)).as_video_stream_profile()
    ds.add_read_only_option(rs.option.depth_units, float(first.depth_scale_m))
    ext = rs.extrinsics()
    ext.rotation, ext.translation = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0], [0.0, 0.0, 0.0]
    dp.register_extrinsics_to(cp, ext)
    recorder = rs.recorder(str(out), dev, compress)
    ds.open(dp)
    cs.open(cp)
    ds.start(lambda f: None)
    cs.start(lambda f: None)
    count = 0
    try:
        for f in itertools.chain([first], it):
            if f.shape != (h, w) or f.intrinsics != first.intrinsics:
                raise ValueError(f"frame {f.index}: size or intrinsics differ from the first frame's")
            for sensor, profile, pixels, bpp in ((ds, dp, f.depth, 2), (cs, cp, f.color_bgr, 3)):
                sf = rs.software_video_frame()
                sf.pixels = np.ascontiguousarray(pixels)
                sf.bpp, sf.stride = bpp, w * bpp
                sf.timestamp = f.timestamp_s * 1000.0
                sf.domain = rs.timestamp_domain.system_time
                sf.frame_number = int(f.index)
                sf.profile = profile
                sensor.on_video_frame(sf)
            count += 1
    finally:
        for sensor in (ds, cs):
            sensor.stop()
            sensor.close()
        del recorder
    return count


def list_devices() -> list[dict[str, str]]:
    """Connected RealSense devices: name, serial, firmware, USB type (for `vfgrasp doctor`)."""
    rs = import_rs()
    out = []
    for d in rs.context().query_devices():
        info = {}
        for key, field in (("name", rs.camera_info.name), ("serial", rs.camera_info.serial_number),
                           ("firmware", rs.camera_info.firmware_version),
                           ("usb", rs.camera_info.usb_type_descriptor)):
            info[key] = d.get_info(field) if d.supports(field) else "?"
        out.append(info)
    return out
