"""`vfgrasp bench perception [--json] [--quick] ...`: latency of the perception loop on a
reproducible synthetic squeeze (fingers closing on a textured two-coloured object that squashes,
drifts and turns, with depth and depth holes), per stage and in total, median and p95, beside the
naive full-frame reference timed in the same run.

Frames are rendered before timing; only perception is timed. One OpenCV thread by default (the
cell computer has two cores shared with librealsense and the controller).
"""

from __future__ import annotations

import argparse
import itertools
import json
import platform
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from vfgrasp_bt.core.perception.background import BackgroundBuilder, detect_object
from vfgrasp_bt.core.perception.colour_model import ObjectModel
from vfgrasp_bt.core.perception.guards import DropGuard, RotationGuard
from vfgrasp_bt.core.perception.ifg import GraspIndexMonitor, IfGThresholds
from vfgrasp_bt.core.perception.naive import NaiveGraspIndexMonitor, NaivePerceiver
from vfgrasp_bt.core.perception.pipeline import Observation, Perceiver
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.perception.synthetic import ObjectSpec, ObjectState, SyntheticScene, squeeze_script
from vfgrasp_bt.core.types import Frame

RESOLUTIONS = ((424, 240), (640, 480), (848, 480), (1280, 720))
POINTS = (100, 300, 1000)
QUICK_RESOLUTIONS = ((424, 240), (848, 480))
QUICK_POINTS = (300,)
ROI_STAGES = ("hand", "object", "contact", "ifg", "guards", "total")
NAIVE_STAGES = ("perceive", "ifg", "guards", "total")
TARGETS = (("848x480", 300, "median", 3.0), ("848x480", 300, "p95", 5.0), ("424x240", 300, "median", 1.5))
MIN_RATIO = 3.0
# the timed monitor's thresholds: part of the bench's fixed workload (every index is computed on
# each frame whatever they are), not tuned thresholds for any food
BENCH_THRESHOLDS = IfGThresholds(ifg1=2.0, ifg2=6.0, ifg3=0.8, ifg4=0.15)


@dataclass
class Sequence:
    frames: list[Frame]
    model: ObjectModel


def make_sequence(width: int, height: int, n_frames: int, seed: int) -> Sequence:
    """Background, detection and a squeeze; deterministic for a given size and seed."""
    scene = SyntheticScene(width, height, seed=seed, depth_hole_share=0.01,
                           obj=ObjectSpec(colors_bgr=((40, 140, 230), (60, 190, 70)), dome_m=0.004))
    settings = PerceptionSettings()
    builder = BackgroundBuilder()
    for i in range(settings.background_frames):
        builder.add(scene.render(0.4, None, index=i))
    start = ObjectState(angle_deg=15.0)
    detection = detect_object(builder.build(), scene.render(0.4, start, index=99), settings)
    if detection is None:
        raise RuntimeError("the synthetic object was not detected")
    steps = squeeze_script(scene, n_frames, start, start_closure=0.45, speed_per_frame=0.003,
                           press_closure=0.03, drift_px_per_frame=0.15 * width / 848,
                           turn_deg_per_frame=0.1)
    frames = [scene.render(s.closure, s.object_state, index=i, timestamp_s=i / 90.0)
              for i, s in enumerate(steps)]
    return Sequence(frames, detection.model)


def _stats(samples_s: list[float]) -> dict[str, float]:
    a = np.asarray(samples_s) * 1000.0
    return {"median_ms": float(np.median(a)), "p95_ms": float(np.percentile(a, 95))}


class _Watch:
    """The grasp indices and the drop and rotation guards a squeeze feeds every frame: the first
    frame starts them, each later one updates them (timed apart by the caller)."""

    def __init__(self, monitor: Any):
        self.monitor, self.drop, self.turn = monitor, DropGuard(15.0), RotationGuard(8.0)
        self.observations: list[Observation] = []
        self.values: list[Any] = []

    def start(self, frame: Any, obs: Observation) -> None:
        self.monitor.start(frame, obs)
        self.drop.start(obs)
        self.turn.start(obs)
        self.observations.append(obs)

    def indices(self, frame: Any, obs: Observation) -> None:
        self.values.append(self.monitor.update(frame, obs))
        self.observations.append(obs)

    def guards(self, obs: Observation) -> None:
        self.drop.update(obs)
        self.turn.update(obs)


def _timed_squeeze(seq: Sequence, watch: _Watch, observe: Any, stages: tuple[str, ...]
                   ) -> tuple[dict[str, dict[str, float]], list[Observation], list]:
    """Every frame through `observe(frame, lap)` (which calls `lap()` after each of its steps), then the
    indices and the guards, each step timed: `stages` names the steps in that order, then the total."""
    times: dict[str, list[float]] = {k: [] for k in stages}
    clock = time.perf_counter
    marks: list[float] = []

    def lap() -> None:
        marks.append(clock())

    for i, frame in enumerate(seq.frames):
        marks.clear()
        lap()
        obs = observe(frame, lap)
        if i == 0:
            watch.start(frame, obs)
            continue
        watch.indices(frame, obs)
        lap()
        watch.guards(obs)
        lap()
        steps = [b - a for a, b in itertools.pairwise(marks)] + [marks[-1] - marks[0]]
        for k, dt in zip(stages, steps, strict=True):
            times[k].append(dt)
    return {k: _stats(v) for k, v in times.items()}, watch.observations, watch.values


def run_roi(seq: Sequence, points: int) -> tuple[dict[str, dict[str, float]], list[Observation], list]:
    settings = PerceptionSettings(track_points=points)
    perceiver = Perceiver(settings)

    def observe(frame: Any, lap: Any) -> Observation:
        hand = perceiver.observe_hand(frame)
        lap()
        obj = perceiver.observe_object(frame, seq.model)
        lap()
        con = perceiver.contact(hand, obj, frame.shape)
        lap()
        return Observation(hand, obj, con, frame.index, frame.timestamp_s)

    return _timed_squeeze(seq, _Watch(GraspIndexMonitor(BENCH_THRESHOLDS, settings)), observe, ROI_STAGES)


def run_naive(seq: Sequence, points: int) -> tuple[dict[str, dict[str, float]], list[Observation], list]:
    settings = PerceptionSettings(track_points=points)
    perceiver = NaivePerceiver(settings)

    def observe(frame: Any, lap: Any) -> Observation:
        obs = perceiver.observe(frame, seq.model)
        lap()
        return obs

    return _timed_squeeze(seq, _Watch(NaiveGraspIndexMonitor(BENCH_THRESHOLDS, settings)), observe, NAIVE_STAGES)


def agreement(roi: tuple[list[Observation], list], naive: tuple[list[Observation], list]) -> dict[str, float]:
    """Largest differences between the two implementations over the sequence."""
    centroid = area = overlap = ifg = 0.0
    for a, b in zip(roi[0], naive[0], strict=True):
        for name, fa in a.hand.fingers.items():
            fb = b.hand.fingers[name]
            if fa.centroid_px and fb.centroid_px:
                centroid = max(centroid, float(np.hypot(*np.subtract(fa.centroid_px, fb.centroid_px))))
            area = max(area, abs(fa.area_px - fb.area_px))
        if a.obj and b.obj:
            centroid = max(centroid, float(np.hypot(*np.subtract(a.obj.centroid_px, b.obj.centroid_px))))
            area = max(area, abs(a.obj.area_px - b.obj.area_px))
        if a.contact and b.contact:
            overlap = max(overlap, max(abs(a.contact.overlap_px(n) - b.contact.overlap_px(n))
                                       for n in a.contact.fingers))
    for va, vb in zip(roi[1], naive[1], strict=True):
        if va.ifg3 is not None and vb.ifg3 is not None:
            ifg = max(ifg, abs(va.ifg3 - vb.ifg3))
    return {"centroid_px": centroid, "area_px": area, "overlap_px": overlap, "ifg3_mm": ifg}


def _parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, got '{text}'") from None
    if w < 64 or h < 48:
        raise argparse.ArgumentTypeError(f"{text} is too small (at least 64x48)")
    return w, h


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="vfgrasp bench perception", description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--quick", action="store_true", help="424x240 and 848x480, 300 points, 60 frames")
    p.add_argument("--frames", type=int, default=None, help="frames per sequence (default 200)")
    p.add_argument("--resolutions", type=_parse_size, nargs="+", metavar="WxH", default=None)
    p.add_argument("--points", type=int, nargs="+", default=None, help="tracked point counts")
    p.add_argument("--threads", type=int, default=1, help="OpenCV threads (default 1)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-naive", action="store_true", help="skip the naive full-frame reference")
    p.add_argument("--check", action="store_true", help="exit 1 when a performance target is missed")
    return p


def evaluate_targets(results: list[dict], naive: bool) -> list[dict]:
    out = []
    for res, pts, stat, limit in TARGETS:
        r = next((r for r in results if r["resolution"] == res and r["points"] == pts), None)
        if r is not None:
            v = r["roi"]["total"][f"{stat}_ms"]
            out.append({"target": f"{res} {pts} points total {stat} <= {limit} ms", "value_ms": v,
                        "ok": v <= limit})
    r = next((r for r in results if r["resolution"] == "848x480" and r["points"] == 300), None)
    if naive and r is not None and r.get("ratio") is not None:
        out.append({"target": f"848x480 300 points >= {MIN_RATIO:g}x faster than naive", "value": r["ratio"],
                    "ok": r["ratio"] >= MIN_RATIO})
    return out


def run(args: argparse.Namespace, progress: Callable[[str], None]) -> dict:
    cv2.setNumThreads(args.threads)
    resolutions = args.resolutions or (QUICK_RESOLUTIONS if args.quick else RESOLUTIONS)
    points = args.points or (QUICK_POINTS if args.quick else POINTS)
    n_frames = args.frames or (60 if args.quick else 200)
    results = []
    total = len(resolutions) * len(points)
    k = 0
    for w, h in resolutions:
        progress(f"rendering {n_frames} frames at {w}x{h} ...")
        seq = make_sequence(w, h, n_frames, args.seed)
        for n in points:
            k += 1
            roi_stats, *roi_out = run_roi(seq, n)
            entry: dict = {"resolution": f"{w}x{h}", "points": n, "roi": roi_stats}
            line = f"[{k}/{total}] {w}x{h} {n} points: roi {roi_stats['total']['median_ms']:.2f} ms"
            if not args.no_naive:
                naive_stats, *naive_out = run_naive(seq, n)
                entry["naive"] = naive_stats
                entry["ratio"] = naive_stats["total"]["median_ms"] / roi_stats["total"]["median_ms"]
                entry["agreement"] = agreement(tuple(roi_out), tuple(naive_out))
                line += f", naive {naive_stats['total']['median_ms']:.2f} ms, x{entry['ratio']:.1f}"
            progress(line)
            results.append(entry)
    return {"benchmark": "perception", "frames": n_frames, "opencv_threads": args.threads,
            "opencv": cv2.__version__, "numpy": np.__version__, "python": platform.python_version(),
            "machine": platform.machine(), "results": results,
            "targets": evaluate_targets(results, not args.no_naive)}


def format_table(report: dict) -> str:
    lines = [f"perception latency, ms per frame: median (p95); {report['frames']} frames, "
             f"{report['opencv_threads']} OpenCV thread(s), OpenCV {report['opencv']}", ""]
    head = f"{'resolution':<10} {'points':>6} " + " ".join(f"{s:>13}" for s in ROI_STAGES)
    if any("naive" in r for r in report["results"]):
        head += f" {'naive total':>14} {'ratio':>6}"
    lines += [head, "-" * len(head)]
    for r in report["results"]:
        cells = " ".join(f"{r['roi'][s]['median_ms']:6.2f} ({r['roi'][s]['p95_ms']:4.1f})" for s in ROI_STAGES)
        naive = r.get("naive")
        tail = (f" {naive['total']['median_ms']:7.2f} ({naive['total']['p95_ms']:4.1f}) {r['ratio']:5.1f}x"
                if naive else "")
        lines.append(f"{r['resolution']:<10} {r['points']:>6} {cells}{tail}")
    if any("agreement" in r for r in report["results"]):
        lines += ["", "largest ROI vs naive differences: " + "; ".join(
            f"{r['resolution']}/{r['points']}: " + ", ".join(f"{k} {v:.3g}" for k, v in r["agreement"].items())
            for r in report["results"] if "agreement" in r)]
    lines += [""] + [f"{'ok  ' if t['ok'] else 'MISS'} {t['target']}: "
                     f"{t.get('value_ms', t.get('value')):.2f}" for t in report["targets"]]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    args = build_parser().parse_args(argv)
    start = time.perf_counter()
    report = run(args, lambda msg: print(msg, file=sys.stderr, flush=True))
    report["wall_s"] = round(time.perf_counter() - start, 1)
    print(json.dumps(report, indent=2) if args.json else format_table(report))
    if args.check and not all(t["ok"] for t in report["targets"]):
        return 1
    return 0
