"""The RealSense drivers through pyrealsense2 with no camera: frames are injected through the
software device, recorded to .db3 with rs.recorder and played back through our driver."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
import pytest

from drivers.realsense import (
    PlaybackCamera,
    PlaybackSettings,
    RealSenseCamera,
    RealSenseSettings,
    import_rs,
    record_frames,
)
from drivers.testing import conformance
from drivers.testing.realsense_recording import INTRINSICS, record_synthetic, synthetic_frame
from vfgrasp_bt.core.errors import ConnectionLost, DependencyNotInstalled, DeviceTimeout


@contextmanager
def playing(path, **settings) -> Iterator[PlaybackCamera]:
    """A started playback of the recording at `path`, stopped again however the block ends."""
    cam = PlaybackCamera(PlaybackSettings(str(path), **settings))
    cam.start()
    try:
        yield cam
    finally:
        cam.stop()


def read_all(cam: PlaybackCamera) -> list:
    out = []
    with pytest.raises(DeviceTimeout) as e:
        while True:
            out.append(cam.read(0.5))
    return out, str(e.value)


def test_playback_returns_every_recorded_frame_exactly(realsense_recording):
    with playing(realsense_recording) as cam:
        frames, end = read_all(cam)
    # the syncer may deliver frame 0's depth and colour apart; at most that first frame is lost
    assert [f.index for f in frames] in ([*range(12)], [*range(1, 12)])
    assert end == f"camera (playback {realsense_recording}): the recording ended after {len(frames)} frames"
    for f in frames:
        want = synthetic_frame(f.index)
        assert np.array_equal(f.color_bgr, want.color_bgr) and np.array_equal(f.depth, want.depth)
        assert f.timestamp_s == pytest.approx(want.timestamp_s, abs=1e-6)
    assert frames[0].intrinsics == INTRINSICS == cam.intrinsics
    assert frames[0].depth_scale_m == pytest.approx(1e-4)


def test_depth_scale_is_read_from_the_device(tmp_path):
    path = record_synthetic(tmp_path / "mm.db3", n=3, depth_scale_m=1e-3)
    with playing(path) as cam:
        assert cam.read(2.0).depth_scale_m == pytest.approx(1e-3)


def test_playback_passes_conformance(realsense_recording):
    conformance.check_camera(PlaybackCamera(PlaybackSettings(str(realsense_recording))))


def test_filters_and_forced_alignment_run(realsense_recording):
    with playing(realsense_recording, align="always", filters=("spatial", "hole_filling")) as cam:
        f = cam.read(2.0)
    assert f.depth.shape == (48, 64) and f.depth[2, 3] != 0  # the hole was filled


def test_a_paused_stream_is_a_frame_timeout_then_the_safe_state(dynamixel_bus, mg400_emulator, lab_cell):
    cam = lab_cell.camera
    cam.read(2.0)
    cam.pause()
    while True:  # frames already queued before the pause
        try:
            cam.read(0.2)
        except DeviceTimeout as e:
            message = str(e)
            break
    assert message in (f"camera (playback {cam.settings.path}): no frame within 0.2 s",
                       f"camera (playback {cam.settings.path}): the recording ended after "
                       f"{cam.frames_read} frames")
    assert lab_cell.make_safe() == []
    assert mg400_emulator.queue == [] and "ResetRobot()" in mg400_emulator.log
    for s in dynamixel_bus.servos.values():
        assert dynamixel_bus.wait_until(lambda s=s: s.goal_current == int(150 // 2.69)
                                        and s.goal_position == s.position)


def test_an_uncompressed_recording_plays_back_the_same_frames(tmp_path):
    frames = [synthetic_frame(i) for i in range(6)]
    small, raw = tmp_path / "small.db3", tmp_path / "raw.db3"
    assert record_frames(frames, small) == record_frames(frames, raw, compress=False) == 6
    assert raw.stat().st_size > small.stat().st_size
    with playing(raw) as cam:
        got, _ = read_all(cam)
    assert len(got) >= 5
    for f in got:
        assert np.array_equal(f.color_bgr, frames[f.index].color_bgr) and np.array_equal(f.depth, frames[f.index].depth)


def test_record_frames_refuses_other_formats(tmp_path):
    with pytest.raises(ValueError, match=r"records only \.db3"):
        record_frames([synthetic_frame(0)], tmp_path / "x.bag")


def test_a_missing_recording_and_a_missing_camera_are_device_errors(tmp_path):
    with pytest.raises(ConnectionLost, match="recording not found"):
        PlaybackCamera(PlaybackSettings(str(tmp_path / "none.db3"))).start()
    rs = import_rs()
    if len(rs.context().query_devices()):
        pytest.skip("a real camera is connected")
    with pytest.raises(ConnectionLost) as e:
        RealSenseCamera(RealSenseSettings(serial="123")).start()
    assert str(e.value) == ("camera (RealSense 123): no RealSense device with serial 123 is connected "
                            "(found: none); check the USB 3 cable")


def test_missing_pyrealsense2_names_the_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "pyrealsense2", None)
    with pytest.raises(DependencyNotInstalled, match=r"in the lab extra: pip install 'vfgrasp-bt\[lab\]'"):
        import_rs()
