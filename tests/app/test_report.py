"""report: IfG and force plots are written as PNG files of a sensible size."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import pytest

from vfgrasp_bt.app.report import plot_force, plot_ifg

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def png_size(path: Path) -> tuple[int, int]:
    assert path.read_bytes()[:8] == PNG_MAGIC
    img = cv2.imread(str(path))
    assert img is not None
    h, w = img.shape[:2]
    return w, h


@dataclass(frozen=True)
class IfgValues:
    ifg1: float | None
    ifg2: float | None
    ifg3: float | None
    ifg4: float | None
    thresholds: dict[str, float]


TH = {"ifg1": 2.0, "ifg2": 6.0, "ifg3": 0.8, "ifg4": 0.15}


def series_dicts(n: int = 12) -> list[tuple[float, dict[str, float | None]]]:
    return [(0.1 * i, {"ifg1": 5.0 - 0.3 * i, "ifg2": 0.5 * i, "ifg3": None if i < 3 else 0.1 * i, "ifg4": 0.01 * i})
            for i in range(n)]


def test_plot_ifg_from_dicts_with_a_decision(tmp_path):
    decision = {"time_s": 1.0, "values": {"index": "ifg2", "thresholds": TH}}
    out = plot_ifg(series_dicts(), decision, tmp_path / "images" / "ifg.png")
    assert out == tmp_path / "images" / "ifg.png"
    assert png_size(out) == (720, 720)  # 8 x 8 in at 90 dpi
    assert 10_000 < out.stat().st_size < 500_000


def test_plot_ifg_from_dataclasses_takes_thresholds_from_the_series(tmp_path):
    series = [(0.1 * i, IfgValues(1.0 * i, None, 0.2, 0.3, TH)) for i in range(5)]
    out = plot_ifg(series, None, tmp_path / "ifg.png")
    assert png_size(out) == (720, 720)


def test_plot_ifg_empty_series(tmp_path):
    out = plot_ifg([], None, tmp_path / "empty.png")
    assert png_size(out) == (720, 720)


def test_plot_force(tmp_path):
    force = [(0.05 * i, {"left": 0.2 * i, "right": 0.18 * i}) for i in range(20)]
    target = [(0.05 * i, {"left": 2.0, "right": 2.0}) for i in range(20)]
    out = plot_force(force, target, tmp_path / "sub" / "force.png")
    assert png_size(out) == (720, 360)
    assert 5_000 < out.stat().st_size < 300_000


def test_plot_force_missing_finger_and_empty(tmp_path):
    out = plot_force([(0.0, {"left": 1.0}), (0.1, {"left": 1.5})], [], tmp_path / "f.png")
    assert png_size(out) == (720, 360)


@pytest.mark.parametrize("fired", ["ifg1", "ifg4"])
def test_plot_ifg_each_fired_index(tmp_path, fired):
    out = plot_ifg(series_dicts(4), {"time_s": 0.2, "values": {"index": fired}}, tmp_path / f"{fired}.png")
    assert out.exists()


def test_plot_stiffness_fit_and_refusal(tmp_path):
    from vfgrasp_bt.app.report import plot_stiffness

    curve = [[-30.0, 0.0, 0], [0.0, 0.0, 0]] + [[0.1 * i, 0.05 + 0.5 * 0.1 * i, 1] for i in range(1, 9)]
    fit = {"kind": "stiffness", "values": {"curve": curve, "measured_n_per_mm": 0.5, "offset_n": 0.05, "r2": 0.999,
                                           "klass": "soft", "stiffness_n_per_mm": 0.5, "modulus_pa": 3.1e4}}
    out = plot_stiffness(fit, tmp_path / "s.png")
    assert png_size(out) == (540, 360)
    refused = {"kind": "stiffness_refused", "message": "poor Hooke's-law fit: R^2 0.2 is below 0.85",
               "values": {"curve": [[0.0, 0.1, 1], [0.1, 0.9, 1], [0.2, 0.2, 1]]}}
    assert png_size(plot_stiffness(refused, tmp_path / "r.png")) == (540, 360)
    assert png_size(plot_stiffness({"kind": "stiffness_refused", "values": {}}, tmp_path / "e.png")) == (540, 360)
