"""The control loop: sense -> perceive -> tick -> act at camera rate, with the safety contract.

On failure, exception, SIGINT, SIGTERM, camera timeout or device error the runner interrupts the
tree (running behaviours get `terminate`), stops the arm, puts the hand in the cell's safe state
and closes the run record. Time comes from the cell's clock (simulated time on the sim cell), so
a run is deterministic and the run timeout does not depend on CPU speed.
"""

from __future__ import annotations

import datetime as _dt
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import py_trees
from py_trees.common import Status

from drivers.cell import Cell
from drivers.guard import GuardedArm, GuardedHand
from vfgrasp_bt.app.record import RunRecord
from vfgrasp_bt.app.run_summary import (
    StageRecord,
    fmt,
    is_short,
    readable_name,
    short_name,
    summary_text,
    truth_disagrees,
)
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import DeviceError
from vfgrasp_bt.core.limits import Limits


@dataclass
class RunOptions:
    timeout_s: float = 120.0
    run_dir: Path | None = None
    runs_root: Path = Path("runs")
    frames_every: int = 1
    progress: Callable[[str], None] | None = None
    handle_signals: bool = True
    quiet: bool = False
    progress_period_s: float = 1.0


@dataclass
class RunResult:
    outcome: str
    reason: str
    run_dir: Path
    summary: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.outcome == "success"


class StopRequested(Exception):
    """A signal asked the run to stop."""


def default_run_dir(root: Path, name: str) -> Path:
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    base = root / f"{stamp}-{name}"
    d, n = base, 1
    while d.exists():
        n += 1
        d = Path(f"{base}-{n}")
    return d


def implicit_children(perception_settings: Any = None) -> list[py_trees.behaviour.Behaviour]:
    """The first children of every tree: sense, then perceive."""
    from behaviours.perceive import Perceive
    from behaviours.sense import Sense

    return [Sense(name="sense"), Perceive(name="perceive", settings=perception_settings)]


class Runner:
    """Runs one tree on one cell and writes one run folder."""

    def __init__(self, tree: py_trees.behaviour.Behaviour, cell: Cell, *, limits: Limits,
                 info: dict[str, Any], resolved_yaml: str = "", options: RunOptions | None = None,
                 implicit: list[py_trees.behaviour.Behaviour] | None = None):
        self.options = options or RunOptions()
        self.cell = cell
        self.limits = limits
        self.info = info
        self.resolved_yaml = resolved_yaml
        self.tree = tree
        kids = implicit if implicit is not None else implicit_children(info.get("perception_settings"))
        self.root = py_trees.composites.Sequence("root", memory=False, children=[*kids, tree])
        self.hand = GuardedHand(cell.hand, limits, cell.clock, cell.force)
        self.arm = GuardedArm(cell.arm, limits)
        self.view = replace(cell.for_behaviours(), hand=self.hand, arm=self.arm)
        self.stages: dict[int, StageRecord] = {}
        self.events: list[dict[str, Any]] = []
        self.series: dict[str, list[tuple[float, Any]]] = {}
        self._stop: str | None = None
        self._last_tip: str = ""
        self._last_msg: str = ""
        self._last_say_s = -1e9
        self.ticks = 0

    # output ----------------------------------------------------------------------------------
    def say(self, text: str) -> None:
        if self.options.quiet:
            return
        if self.options.progress is not None:
            self.options.progress(text)
            return
        try:
            print(text, file=sys.stderr, flush=True)
        except OSError:  # a closed pipe (`| head`) must not stop the cell: go quiet instead
            self.options.quiet = True

    # signals ---------------------------------------------------------------------------------
    @contextmanager
    def _signals(self) -> Iterator[None]:
        if not self.options.handle_signals or threading.current_thread() is not threading.main_thread():
            yield
            return

        def handler(signum: int, _frame: Any) -> None:
            self._stop = signal.Signals(signum).name

        old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield
        finally:
            for s, h in old.items():
                signal.signal(s, h)

    # bookkeeping -----------------------------------------------------------------------------
    def _visit(self, now_s: float, record: RunRecord) -> None:
        from behaviours.base import VfBehaviour

        for node in self.root.iterate():
            if not isinstance(node, VfBehaviour):
                continue
            if node.tag not in ("sense", "perceive"):
                st = self.stages.get(id(node))
                if st is None:
                    st = self.stages[id(node)] = StageRecord(node.name, node.tag)
                st.observe(node.status, now_s, node.feedback_message)
            for ev in node.take_events():
                self._event(ev, record)

    def _event(self, ev: Any, record: RunRecord) -> None:
        payload = {"time_s": ev.time_s, "stage": ev.stage, "kind": ev.kind, "message": ev.message,
                   "values": dict(ev.values)}
        if ev.snapshot:
            payload["image"] = self._snapshot(ev, record)
        self.events.append(payload)
        record.event(payload)
        values = ", ".join(f"{k}={fmt(v)}" for k, v in ev.values.items() if is_short(v))
        self.say(f"[{ev.time_s:7.2f} s] {readable_name(ev.stage)}: {ev.kind} {ev.message}"
                 f"{f' ({values})' if values else ''}")

    def _snapshot(self, ev: Any, record: RunRecord) -> str | None:
        frame = self.root.children[0].read(K.CAMERA_FRAME) if self.root.children else None
        if frame is None:
            return None
        image = frame.color_bgr
        try:
            from vfgrasp_bt.core.perception.overlay import draw_overlay

            try:
                obs = py_trees.blackboard.Blackboard.get(K.OBSERVATION)
            except KeyError:
                obs = None
            if obs is not None:
                lines = [f"{short_name(ev.stage)}: {ev.kind}"]
                lines += [f"{k} = {fmt(v)}" for k, v in ev.values.items() if is_short(v)][:6]
                image = draw_overlay(frame, obs, text=lines)
        except Exception:  # noqa: BLE001 - a report picture must never stop a run
            pass
        finger = ev.values.get("finger")
        label = f"{short_name(ev.stage)}_{ev.kind}{f'_{finger}' if isinstance(finger, str) else ''}"
        safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in label)[:60]
        return record.image(f"{len(record.images):03d}_{safe}.png", image)

    def _log_tick(self, now_s: float, record: RunRecord) -> None:
        sense = self.root.children[0]
        frame = sense.read(K.CAMERA_FRAME)
        if frame is not None:
            record.frame(frame)
        record.message("/hand/state", now_s, sense.read(K.HAND_STATE))
        record.message("/arm/state", now_s, sense.read(K.ARM_STATE))
        force = sense.read(K.FORCE_N)
        if force is not None:
            record.message("/force", now_s, force)
            self.series.setdefault("force_n", []).append((now_s, dict(force)))
        bb = {}
        for key in (K.IFG, K.GRASP_DECISION, K.FORCE_TARGET, K.STIFFNESS, K.REGRASP_COUNT):
            try:
                v = py_trees.blackboard.Blackboard.get(key)
            except KeyError:
                continue
            bb[key] = v
        ifg = bb.get(K.IFG)
        if ifg is not None:
            self.series.setdefault("ifg", []).append((now_s, ifg))
        target = bb.get(K.FORCE_TARGET)
        if target is not None:
            self.series.setdefault("force_target_n", []).append((now_s, dict(target)))
        record.message("/blackboard", now_s, bb)
        record.message("/tree", now_s, {"tick": self.ticks, "tip": self._last_tip,
                                        "status": self.tree.status.value})

    def _progress(self, now_s: float) -> None:
        """A line when the running stage changes, and at most once per `progress_period_s` of cell
        time while it runs, when its feedback (e.g. the grasp indices) has changed."""
        tip = self.tree.tip()
        name = tip.name if tip is not None else ""
        msg = tip.feedback_message if tip is not None else ""
        changed = name != self._last_tip
        periodic = msg != self._last_msg and now_s - self._last_say_s >= self.options.progress_period_s
        if changed or periodic:
            self._last_tip, self._last_msg, self._last_say_s = name, msg, now_s
            self.say(f"[{now_s:7.2f} s] {readable_name(name)}{f': {msg}' if msg else ''}")

    # the loop --------------------------------------------------------------------------------
    def run(self) -> RunResult:
        opts = self.options
        run_dir = opts.run_dir or default_run_dir(opts.runs_root, str(self.info.get("recipe", "run")))
        self.run_dir = run_dir
        record = RunRecord(run_dir, opts.frames_every)
        if self.resolved_yaml:
            record.write_text("recipe.resolved.yaml", self.resolved_yaml)
        outcome, reason, error_text = "error", "", ""
        wall0 = time.perf_counter()
        t0 = None
        safe_problems: list[str] = []
        with self._signals():
            try:
                # values left by an earlier run in this process (the py_trees blackboard is global)
                # must not leak into this one; the clients this tree registered stay
                py_trees.blackboard.Blackboard.storage.clear()
                self.cell.connect()
                t0 = self.cell.clock.now()
                for node in self.root.iterate():
                    node.setup(cell=self.view)
                self.say(f"running {self.info.get('recipe', '?')} on cell {self.cell.name} -> {run_dir}")
                while True:
                    if self._stop:
                        raise StopRequested(self._stop)
                    self.root.tick_once()
                    self.ticks += 1
                    self.cell.act()
                    now = self.cell.clock.now()
                    self._visit(now, record)
                    self._log_tick(now, record)
                    self._progress(now)
                    if self.tree.status == Status.SUCCESS:
                        outcome = "success"
                        break
                    if self.tree.status == Status.FAILURE:
                        outcome = "failure"
                        reason = self._failure_reason()
                        break
                    if self._stop:
                        raise StopRequested(self._stop)
                    if now - t0 > opts.timeout_s:
                        outcome, reason = "timeout", f"run timeout {opts.timeout_s:g} s reached"
                        break
            except StopRequested as e:
                outcome, reason = "interrupted", f"stopped by {e}"
            except KeyboardInterrupt:
                outcome, reason = "interrupted", "stopped by KeyboardInterrupt"
            except DeviceError as e:
                outcome, reason = "device_error", str(e)
            except Exception as e:  # noqa: BLE001 - any bug must still end in the safe state
                outcome, reason = "error", f"{type(e).__name__}: {e}"
                error_text = traceback.format_exc()
            finally:
                interrupted = self._interrupt_tree()
                safe_problems = self.cell.make_safe()
                now = self.cell.clock.now()
                try:
                    self._visit(now, record)
                except Exception:  # noqa: BLE001
                    pass
                summary = self._summary(outcome, reason, error_text, now - (t0 if t0 is not None else now),
                                        time.perf_counter() - wall0, safe_problems, interrupted)
                try:
                    summary["plots"] = self._plots(record)
                except Exception as e:  # noqa: BLE001 - a plot must never lose the record
                    summary["plots_error"] = str(e)
                record.close(summary)
                try:
                    from vfgrasp_bt.app.report_html import write_html

                    write_html(record.dir)
                except Exception as e:  # noqa: BLE001 - the record is complete without the page
                    self.say(f"warning: report.html not written: {e}")
                self.cell.close()
        self.say(summary_text(summary, run_dir))
        return RunResult(outcome, reason, run_dir, summary)

    def _interrupt_tree(self) -> list[str]:
        """Terminate every running behaviour; returns the names that were running."""
        running = [n.name for n in self.root.iterate() if n.status == Status.RUNNING]
        try:
            self.root.stop(Status.INVALID)
        except Exception as e:  # noqa: BLE001 - keep going to the safe state
            self.say(f"warning: terminating the tree raised {type(e).__name__}: {e}")
        return running

    def _failure_reason(self) -> str:
        reasons = [e for e in self.events if e["kind"] == "failure"]
        if reasons:
            last = reasons[-1]
            return f"{readable_name(last['stage'])}: {last['message']}"
        tip = self.tree.tip()
        return f"{tip.name}: {tip.feedback_message}" if tip is not None else "the tree failed"

    def _summary(self, outcome: str, reason: str, error_text: str, sim_s: float, wall_s: float,
                 safe_problems: list[str], interrupted: list[str]) -> dict[str, Any]:
        truth = None
        if self.cell.truth is not None:
            try:
                truth = self.cell.truth.ground_truth()
            except Exception as e:  # noqa: BLE001
                truth = {"error": str(e)}
        decisions = [e for e in self.events if e["kind"] not in ("failure",)]
        return {
            **{k: v for k, v in self.info.items() if k != "perception_settings"},
            "cell": self.cell.name,
            # where the eye-in-hand camera sat (a replay of this run measures in the same hand frame)
            "camera_in_hand": (self.cell.config or {}).get("camera_in_hand"),
            "outcome": outcome,
            "failure_reason": reason,
            "error_traceback": error_text or None,
            "cell_time_s": round(sim_s, 4),
            "wall_time_s": round(wall_s, 3),
            "ticks": self.ticks,
            "stages": [{**vars(s), "name": readable_name(s.path)} for s in self.stages.values()],
            "decisions": decisions,
            "failures": [e for e in self.events if e["kind"] == "failure"],
            "limit_clamps": {"hand": dict(self.hand.clamps), "arm": dict(self.arm.clamps)},
            "interrupted_behaviours": interrupted,
            "safe_state": {"applied": not safe_problems, "problems": safe_problems,
                           "hand": self.cell.safe_state.hand, "current_ma": self.cell.safe_state.current_ma},
            "ground_truth": truth,
            "ground_truth_disagrees": truth_disagrees(outcome, truth,
                                                      placed=any(e["kind"] == "placed" for e in decisions)),
        }

    def _plots(self, record: RunRecord) -> list[str]:
        from vfgrasp_bt.app.report import plot_force, plot_ifg, plot_stiffness

        out = []
        if self.series.get("ifg"):
            decision = next((e for e in reversed(self.events) if e["kind"] == "grasp_complete"), None)
            out.append(plot_ifg(self.series["ifg"], decision, record.dir / "images" / "ifg.png"))
        if self.series.get("force_target_n") and self.series.get("force_n"):
            out.append(plot_force(self.series["force_n"], self.series["force_target_n"],
                                  record.dir / "images" / "force.png"))
        probe = next((e for e in reversed(self.events) if e["kind"] in ("stiffness", "stiffness_refused")
                      and e["values"].get("curve")), None)
        if probe is not None:
            out.append(plot_stiffness(probe, record.dir / "images" / "stiffness.png"))
        return [str(Path(p).relative_to(record.dir)) for p in out]

def run_recipe(recipe: Any, cell: Cell, options: RunOptions | None = None, registry: Any = None) -> RunResult:
    """Build a loaded recipe's tree and run it on `cell`."""
    from vfgrasp_bt.app.recipe.builder import build_tree

    tree = build_tree(recipe, registry)
    info = {"recipe": recipe.name, "recipe_path": str(recipe.path), "recipe_sha256": recipe.sha256,
            "object": dict(recipe.object or {}), "perception_settings": recipe.perception}
    opts = options or RunOptions()
    if opts.run_dir is None:
        opts = replace(opts, run_dir=default_run_dir(opts.runs_root, recipe.name))
    return Runner(tree, cell, limits=recipe.limits, info=info, resolved_yaml=recipe.resolved_yaml(),
                  options=opts).run()
