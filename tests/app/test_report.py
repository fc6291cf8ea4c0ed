"""report: the IfG, force, timing and stiffness plots are written as PNG files of a sensible size,
with units on their axes and scales a first-frame spike does not flatten."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import pytest

from vfgrasp_bt.app.report import (
    index_label,
    plot_cycle_timing,
    plot_force,
    plot_ifg,
    robust_limits,
    run_plots,
)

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
    assert png_size(out) == (810, 810)  # 9 x 9 in at 90 dpi
    assert 10_000 < out.stat().st_size < 500_000


def test_plot_ifg_from_dataclasses_takes_thresholds_from_the_series(tmp_path):
    series = [(0.1 * i, IfgValues(1.0 * i, None, 0.2, 0.3, TH)) for i in range(5)]
    out = plot_ifg(series, None, tmp_path / "ifg.png")
    assert png_size(out) == (810, 810)


def test_plot_ifg_empty_series(tmp_path):
    out = plot_ifg([], None, tmp_path / "empty.png")
    assert png_size(out) == (810, 810)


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


def test_every_grasp_index_axis_names_its_unit():
    assert [index_label(n) for n in ("ifg1", "ifg2", "ifg3", "ifg4")] == [
        "IFG1 (px²)\nsatisfied below", "IFG2 (px)\nsatisfied above", "IFG3 (mm)\nsatisfied above",
        "IFG4 (share)\nsatisfied above"]


def test_a_first_frame_spike_is_clipped_and_the_threshold_stays_visible():
    values = [17.0, 5.6, 0.9] + [0.1 + 0.01 * (i % 5) for i in range(60)]
    lo, hi = robust_limits(values, [0.02])
    assert hi < 1.0, "the spike is off scale"
    assert lo < 0.02 < hi and (0.02 - lo) / (hi - lo) > 0.05, "the threshold is clear of the bottom edge"
    assert robust_limits([0.1, 0.2], [0.5])[1] > 0.5, "the threshold is always inside"
    assert robust_limits([], [0.3]) == pytest.approx((0.3 - 0.12 * 0.3, 0.6 + 0.12 * 0.3))
    lo, hi = robust_limits([2.0, 2.0], [])
    assert lo < 2.0 < hi


def test_plot_ifg_with_a_spike(tmp_path):
    series = [(0.1 * i, {"ifg1": 17.0 if i == 0 else 0.1, "ifg2": 0.2, "ifg3": 0.05, "ifg4": 0.01 * i})
              for i in range(30)]
    out = plot_ifg(series, {"time_s": 3.0, "values": {"index": "ifg4", "value": 0.3, "thresholds": TH}},
                   tmp_path / "ifg.png")
    assert png_size(out) == (810, 810)


def test_plot_cycle_timing(tmp_path):
    n = 50
    series = {"read": [5.0] * n, "perceive": [7.0] * n, "tick": [1.0] * n, "act": [0.5] * n, "total": [13.5] * n}
    timing = {"period_ms": 33.3, "cycles": n, "overruns": 0, "series_ms": series, "steps_ms": {}}
    assert png_size(plot_cycle_timing(timing, tmp_path / "t.png")) == (810, 342)
    assert png_size(plot_cycle_timing({"series_ms": {"total": [1.0]}}, tmp_path / "u.png")) == (810, 342)


def test_run_plots_draw_the_force_whenever_it_was_measured(tmp_path):
    force = [(0.1 * i, {"left": 0.1 * i, "right": 0.1 * i}) for i in range(10)]
    assert run_plots(tmp_path, {"force_n": force}, []) == ["images/force.png"]
    assert run_plots(tmp_path, {"force_n": force, "force_target_n": force}, []) == ["images/force.png"]
    assert run_plots(tmp_path / "none", {}, []) == []
    probe = {"kind": "stiffness_refused", "message": "no load", "values": {"curve": [[0.0, 0.1, 1]]}}
    assert run_plots(tmp_path, {"ifg": series_dicts()}, [probe]) == ["images/ifg.png", "images/stiffness.png"]
