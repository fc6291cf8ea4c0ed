"""`vfgrasp bench cycle [--json] [--cycles N] [--recording FILE.db3]`: the control cycle on the hardware path.

Read -> perceive -> tick -> act, measured where it runs. The frames are a simulated squeeze of the
cream puff at 848x480 and 90 fps, recorded (uncompressed, as a camera delivers them) to a `.db3` and
played back through the RealSense driver with real-time playback off (each read returns the next
frame at once, so a cycle costs its own work and no camera wait); the hand is the Dynamixel driver on
the pseudo-terminal servo emulator, the arm the MG400 driver on its TCP emulator, both emulators in
another process so that they do not share the runner's interpreter. The recipe (`RECIPE_TEXT`: the
cream puff's values, no arm move) captures the background, waits for the item, learns its colours,
closes until contact and squeezes until an index fires; it runs again on the recording until at
least N cycles are measured.

The baseline, measured in the same run between those runs: the same cycles with neither perception
nor the tree (read and act only). Figures: p50 / p95 / max per step, overruns (cycles longer than the
frame period), the ratio to the baseline, the perception stages and the tick per running stage.
Exit 0 when the whole cycle's p95 is at most half the frame period with no overrun, 2 when not.
"""

from __future__ import annotations

import json
import logging
import queue
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import py_trees
from py_trees.common import Status

from behaviours.perceive import Perceive
from behaviours.sense import Sense

FPS, RESOLUTION = 90, "848x480"
PERIOD_MS = 1000.0 / FPS
TARGET_P95_MS = PERIOD_MS / 2
STEPS = ("read", "perceive", "tick", "act", "total")
RECIPE_TEXT = """\
recipe: cycle-squeeze
version: 1
description: The cream puff's squeeze where the arm already is (no arm move), for the cycle bench.
extends: cream_puff.yaml
tree:
  sequence:
    memory: true
    children:
      - capture_background: {}
      - wait_for_object: {}
      - detect_object: {}
      - close_until_contact: {speed: $contact_speed, stall_frames: $contact_stall_frames,
                              overlap_px: $contact_overlap_px}
      - squeeze: {thresholds: $squeeze_thresholds, speed: $squeeze_speed, max_travel: $max_travel,
                  settle_frames: $squeeze_settle_frames}
"""


# -- timing ---------------------------------------------------------------------------------------------


_now = time.perf_counter


@dataclass
class Timeline:
    """Per-cycle step times (ms) of one or more runs, from marks the timed stages and the act leave."""

    steps: dict[str, list[float]] = field(default_factory=lambda: {s: [] for s in STEPS})
    parts: dict[str, list[float]] = field(default_factory=dict)  # inside read and perceive (wall)
    stage_tick: dict[str, list[float]] = field(default_factory=dict)  # tick time by the running stage
    cycle_stage: list[str] = field(default_factory=list)  # the running stage of each cycle, in order
    start: float | None = None  # this cycle's read began
    mark: float | None = None  # the last step of this cycle ended

    def step(self, name: str, since: float, until: float) -> float:
        ms = (until - since) * 1000.0
        self.steps[name].append(ms)
        self.mark = until
        return ms

    def cycle_start(self, now: float) -> None:
        if self.start is not None:
            self.step("total", self.start, now)
        self.start, self.mark = now, None

    def run_end(self, now: float) -> None:
        """The last cycle of a run ends with the run (there is no next read)."""
        if self.start is not None:
            self.step("total", self.start, now)
        self.start = self.mark = None

    def timed(self, fn: Callable[..., Any], name: str) -> Callable[..., Any]:
        def run(*args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.parts.setdefault(name, []).append((time.perf_counter() - t0) * 1000.0)
        return run


class TimedSense(Sense):
    """`sense`, marking the start of a cycle and its read time."""

    timeline: Timeline

    def update(self) -> Status:
        t0 = _now()
        self.timeline.cycle_start(t0)
        try:
            return super().update()
        finally:
            self.timeline.step("read", t0, _now())


class TimedPerceive(Perceive):
    """`perceive`, timing itself and its stages (hand, object, contact)."""

    timeline: Timeline

    def attach(self, timeline: Timeline) -> TimedPerceive:
        self.timeline = timeline
        p = self.perceiver
        p.observe_hand = timeline.timed(p.observe_hand, "perceive.hand")  # type: ignore[method-assign]
        p.observe_object = timeline.timed(p.observe_object, "perceive.object")  # type: ignore[method-assign]
        p.contact = timeline.timed(p.contact, "perceive.contact")  # type: ignore[method-assign]
        return self

    def update(self) -> Status:
        t0 = _now()
        try:
            return super().update()
        finally:
            self.timeline.step("perceive", t0, _now())


class Cycles(py_trees.behaviour.Behaviour):
    """The baseline's tree: running for `n` ticks, then success."""

    def __init__(self, n: int):
        super().__init__("cycles")
        self.n = n
        self.count = 0

    def update(self) -> Status:
        self.count += 1
        return Status.SUCCESS if self.count >= self.n else Status.RUNNING


def stats(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"p50": None, "p95": None, "max": None}
    v = sorted(values)
    return {"p50": round(v[(len(v) - 1) // 2], 3), "p95": round(v[int(0.95 * (len(v) - 1))], 3),
            "max": round(v[-1], 3)}


# -- the recording --------------------------------------------------------------------------------------


class RecordingCamera:
    """A camera that also hands every frame it reads to `sink`."""

    def __init__(self, camera: Any, sink: Callable[[Any], None]):
        self.camera, self.sink = camera, sink

    @property
    def intrinsics(self) -> Any:
        return self.camera.intrinsics

    def start(self) -> None:
        self.camera.start()

    def stop(self) -> None:
        self.camera.stop()

    def read(self, timeout_s: float) -> Any:
        frame = self.camera.read(timeout_s)
        self.sink(frame)
        return frame


def record_squeeze(recipe: Any, path: Path, run_dir: Path) -> dict[str, Any]:
    """Run `recipe` on the simulated cell at 848x480 and 90 fps with the arm already at the grasp pose,
    writing every frame the run reads to `path` (streamed: frames are not held in memory)."""
    from drivers.cell import load_cell_config
    from drivers.realsense import record_frames
    from drivers.sim.cell import make_sim_cell
    from vfgrasp_bt.app.runner import RunOptions, run_recipe
    from vfgrasp_bt.core.types import Pose

    config = load_cell_config("sim_848")
    config["fps"] = FPS
    cell = make_sim_cell(config, object=recipe.object["sim"], seed=0, randomise=False)
    cell.connect()
    pose = recipe.params["grasp_pose"]
    motion = cell.arm.move_to(Pose(pose["x_mm"], pose["y_mm"], pose["z_mm"], pose.get("r_deg", 0.0)), 150.0)
    while not motion.done():  # the frames of the move are not recorded: the emulated arm starts there
        cell.camera.read(1.0)
    frames: queue.Queue[Any] = queue.Queue(maxsize=8)
    written: list[int] = []
    failed: list[BaseException] = []

    def write() -> None:
        try:
            written.append(record_frames(iter(frames.get, None), path, fps=FPS, compress=False))
        except BaseException as e:  # noqa: BLE001 - handed to the reading side, which stops the run
            failed.append(e)

    def sink(frame: Any) -> None:
        while not failed:
            try:
                frames.put(frame, timeout=1.0)
                return
            except queue.Full:
                continue
        raise RuntimeError(f"recording {path} failed: {failed[0]}")

    writer = threading.Thread(target=write, name="record", daemon=True)
    writer.start()
    try:
        result = run_recipe(recipe, replace(cell, camera=RecordingCamera(cell.camera, sink)),
                            RunOptions(timeout_s=60.0, run_dir=run_dir, frames_every=0, quiet=True,
                                       handle_signals=False))
    finally:
        if not failed:
            frames.put(None)
        writer.join()
    if failed:
        raise RuntimeError(f"recording {path} failed: {failed[0]}")
    return {"frames": written[0] if written else 0, "outcome": result.outcome, "reason": result.reason,
            "path": str(path)}


# -- the runs -------------------------------------------------------------------------------------------


def play(recipe: Any, config_path: Path, timeline: Timeline, run_dir: Path, baseline_cycles: int | None = None
         ) -> dict[str, Any]:
    """One run on the hardware cell: the recipe (timed), or with `baseline_cycles` the same number of
    cycles without perception and the tree. Returns the run's outcome, cycles and summary."""
    from drivers.cell import load_cell_config, make_cell
    from vfgrasp_bt.app.recipe.builder import build_tree
    from vfgrasp_bt.app.runner import Runner, RunOptions

    py_trees.blackboard.Blackboard.clear()
    cell = make_cell(load_cell_config(config_path))
    cell.camera.read = timeline.timed(cell.camera.read, "read.camera")  # type: ignore[method-assign]
    cell.hand.state = timeline.timed(cell.hand.state, "read.hand")  # type: ignore[method-assign]
    sense = TimedSense(name="sense")
    sense.timeline = timeline
    implicit: list[Any] = [sense]
    if baseline_cycles is None:
        tree = build_tree(recipe)
        implicit.append(TimedPerceive(name="perceive", settings=recipe.perception).attach(timeline))
    else:
        tree = Cycles(baseline_cycles)
    info = {"recipe": recipe.name, "recipe_path": str(recipe.path), "recipe_sha256": recipe.sha256,
            "object": dict(recipe.object or {}), "perception_settings": recipe.perception}
    runner = Runner(tree, cell, limits=recipe.limits, info=info, implicit=implicit,
                    options=RunOptions(timeout_s=60.0, run_dir=run_dir, frames_every=0, quiet=True,
                                       handle_signals=False))
    act = cell.act

    def timed_act() -> None:
        t0 = _now()
        if timeline.mark is not None:  # the tree's tick: from the end of perceive (or read) to here
            tick_ms = timeline.step("tick", timeline.mark, t0)
            tip = tree.tip()
            stage = getattr(tip, "tag", tip.name) if tip else "-"
            timeline.stage_tick.setdefault(stage, []).append(tick_ms)
            timeline.cycle_stage.append(stage)
        act()
        timeline.step("act", t0, _now())

    cell.act = timed_act  # type: ignore[method-assign]
    result = runner.run()
    timeline.run_end(timeline.mark or _now())
    return {"outcome": result.outcome, "reason": result.reason, "cycles": runner.ticks, "summary": result.summary,
            "hand_retries": cell.hand.retry_count}


def from_summaries(summaries: list[dict[str, Any]]) -> dict[str, list[float]] | None:
    """The runner's own per-cycle timing (`summary["cycle_timing"]["series_ms"]`), runs joined; None when the
    runner does not record it."""
    series = [s.get("cycle_timing", {}).get("series_ms") for s in summaries]
    if not series or any(not isinstance(x, dict) for x in series):
        return None
    return {step: [v for x in series for v in x.get(step, [])] for step in STEPS}


def measure(cycles: int, recording: Path | None, progress: Callable[[str], None]) -> dict[str, Any]:
    from drivers.testing.emulator_process import Emulators
    from drivers.testing.settings import lab_config_text
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import trees_root

    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        (work / "cycle_squeeze.yaml").write_text(RECIPE_TEXT)
        recipe = load_recipe(work / "cycle_squeeze.yaml", roots=[trees_root()])
        path = recording or work / "squeeze.db3"
        if path.exists():
            made: dict[str, Any] = {"path": str(path), "reused": True}
        else:
            progress(f"recording the simulated squeeze at {RESOLUTION}, {FPS} fps -> {path} ...")
            made = record_squeeze(recipe, path, work / "record")
            progress(f"recorded {made['frames']} frames ({made['outcome']})")
        pose = recipe.params["grasp_pose"]
        home = (float(pose["x_mm"]), float(pose["y_mm"]), float(pose["z_mm"]), float(pose.get("r_deg", 0.0)))
        timed, base = Timeline(), Timeline()
        runs: list[dict[str, Any]] = []
        with Emulators(home) as emus:
            config = work / "emulated.yaml"
            # the config reads the bus's `port` and the robot's `ports`, which the addresses carry
            config.write_text(lab_config_text(emus.addresses, emus.addresses, path))  # type: ignore[arg-type]
            while sum(r["cycles"] for r in runs) < cycles:
                k = len(runs)
                emus.reset()
                run = play(recipe, config, timed, work / f"run{k}")
                emus.reset()
                play(recipe, config, base, work / f"base{k}", baseline_cycles=run["cycles"])
                runs.append(run)
                progress(f"run {k + 1}: {run['cycles']} cycles, {run['outcome']}"
                         f"{': ' + run['reason'] if run['reason'] else ''} "
                         f"({sum(r['cycles'] for r in runs)}/{cycles})")
                if run["cycles"] < 10:
                    raise SystemExit(f"error: the recipe ran only {run['cycles']} cycles on the recording "
                                     f"({run['outcome']}: {run['reason']})")
    runner_series = from_summaries([r["summary"] for r in runs])
    series = runner_series or timed.steps
    return report(series, base, timed, runs, made, "runner" if runner_series else "bench")


def report(series: dict[str, list[float]], baseline: Timeline, timed: Timeline, runs: list[dict[str, Any]],
           recording: dict[str, Any], source: str) -> dict[str, Any]:
    steps = {s: stats(series[s]) for s in STEPS}
    base = {s: stats(baseline.steps[s]) for s in STEPS}
    overruns = sum(t > PERIOD_MS for t in series["total"])
    by_stage: dict[str, int] = {}
    if len(timed.cycle_stage) == len(series["total"]):  # where the overruns fell
        for stage, t in zip(timed.cycle_stage, series["total"], strict=True):
            if t > PERIOD_MS:
                by_stage[stage] = by_stage.get(stage, 0) + 1
    p95 = steps["total"]["p95"]
    ratio = {s: round(steps[s]["p95"] / base[s]["p95"], 2) if steps[s]["p95"] and base[s]["p95"] else None
             for s in ("read", "act", "total")}
    return {
        "benchmark": "cycle", "resolution": RESOLUTION, "fps": FPS, "period_ms": round(PERIOD_MS, 3),
        "timing_from": source, "recording": recording, "cycles": len(series["total"]), "overruns": overruns,
        "overruns_by_stage": by_stage,
        "steps_ms": steps,
        "baseline": {"what": "the same cycles without perception and the tree", "cycles": len(baseline.steps["total"]),
                     "overruns": sum(t > PERIOD_MS for t in baseline.steps["total"]), "steps_ms": base},
        "ratio_p95_to_baseline": ratio,
        "hand_retries": sum(r["hand_retries"] for r in runs),
        "parts_ms": {k: stats(v) for k, v in sorted(timed.parts.items())},
        "tick_by_stage_ms": {k: {"cycles": len(v), **stats(v)} for k, v in timed.stage_tick.items()},
        "runs": [{"outcome": r["outcome"], "reason": r["reason"], "cycles": r["cycles"],
                  "hand_retries": r["hand_retries"]} for r in runs],
        "target": {"p95_total_ms": round(TARGET_P95_MS, 3), "overruns": 0,
                   "ok": p95 is not None and p95 <= TARGET_P95_MS and overruns == 0},
    }


def format_report(r: dict[str, Any]) -> str:
    def ms(x: float | None) -> str:
        return "-" if x is None else f"{x:7.2f}"

    lines = [f"control cycle on the hardware path: {r['cycles']} cycles in {len(r['runs'])} runs of a squeeze, "
             f"{r['resolution']} at {r['fps']} fps played back (real time off), Dynamixel hand and MG400 on "
             f"emulators in another process; timing from the {r['timing_from']}", "",
             f"{'step':10} {'p50 ms':>8} {'p95 ms':>8} {'max ms':>8}   {'baseline p95':>12}  ratio"]
    for s in STEPS:
        st, b = r["steps_ms"][s], r["baseline"]["steps_ms"][s]
        ratio = r["ratio_p95_to_baseline"].get(s)
        lines.append(f"{s:10} {ms(st['p50'])} {ms(st['p95'])} {ms(st['max'])}   "
                     f"{ms(b['p95']):>12}  {'' if ratio is None else f'{ratio:.2f}x'}")
    lines += ["", f"overruns (cycle > {r['period_ms']:.2f} ms): {r['overruns']} of {r['cycles']}; baseline "
                  f"{r['baseline']['overruns']} of {r['baseline']['cycles']}; hand transactions retried: "
                  f"{r['hand_retries']}"
                  + (", by running stage: " + ", ".join(f"{k} {n}" for k, n in r["overruns_by_stage"].items())
                     if r.get("overruns_by_stage") else ""),
              "inside the steps (p50 / p95 / max ms): " + "; ".join(
                  f"{k} {ms(v['p50']).strip()} / {ms(v['p95']).strip()} / {ms(v['max']).strip()}"
                  for k, v in r["parts_ms"].items()),
              "tick by running stage (cycles, p95 ms): " + "; ".join(
                  f"{k} {v['cycles']}, {ms(v['p95']).strip()}" for k, v in r["tick_by_stage_ms"].items())]
    t = r["target"]
    lines.append(f"{'ok  ' if t['ok'] else 'MISS'} whole cycle p95 {ms(r['steps_ms']['total']['p95']).strip()} ms "
                 f"<= {t['p95_total_ms']:.2f} ms (half the frame period) with no overrun")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from vfgrasp_bt.app.bench._args import BenchParser

    p = BenchParser(prog="vfgrasp bench cycle", description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--cycles", type=int, default=2000, help="measured cycles, at least (default 2000)")
    p.add_argument("--recording", type=Path, metavar="FILE.db3",
                   help="the squeeze's frames: played back when the file exists, else recorded there and kept "
                        "(default: recorded into a temporary folder)")
    args = p.parse_args(argv)
    if args.cycles < 1:
        p.error("--cycles must be at least 1")
    if args.recording is not None and args.recording.suffix != ".db3":
        p.error(f"--recording must be a .db3 file, got {args.recording}")
    # a retried hand transaction is counted in the result; one warning line each would bury the table
    hand_log = logging.getLogger("drivers.dynamixel_hand")
    level = hand_log.level
    hand_log.setLevel(logging.ERROR)
    try:
        r = measure(args.cycles, args.recording, lambda msg: print(msg, file=sys.stderr, flush=True))
    finally:
        hand_log.setLevel(level)
    print(json.dumps(r, indent=2) if args.json else format_report(r))
    return 0 if r["target"]["ok"] else 2

