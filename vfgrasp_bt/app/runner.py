"""The control loop: sense -> perceive -> tick -> act at camera rate, with the safety contract.

The recipe tree runs under a `py_trees.trees.BehaviourTree` whose root is `sense`, `perceive` and
the recipe: users attach visitors and pre/post-tick handlers (`run_recipe(..., visitors=[...],
pre_tick_handlers=[...], post_tick_handlers=[...])`), which run inside the tick step.

On failure, exception, SIGINT, SIGTERM, camera timeout, device error or a run record that cannot
be written, the runner interrupts the tree (running behaviours get `terminate`), stops the arm,
puts the hand in the cell's safe state, records that as an event with the hand state after it,
and closes the run record. Time comes from the cell's clock (simulated time on the sim cell), so
a run is deterministic and the run timeout does not depend on CPU speed.
"""

from __future__ import annotations

import logging
import os
import signal
import socket
import threading
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any

import py_trees
from py_trees.common import Status

from drivers.cell import Cell
from drivers.guard import GuardedArm, GuardedHand
from vfgrasp_bt.app.cycle_timing import CycleTimes, StepVisitor, TimedCamera
from vfgrasp_bt.app.live import LiveError, LiveSink
from vfgrasp_bt.app.record import RecordError, RunRecord, claim_run_dir, create_run_dir, to_jsonable
from vfgrasp_bt.app.run_info import run_metadata
from vfgrasp_bt.app.run_options import RunOptions, RunResult, StopRequested
from vfgrasp_bt.app.run_summary import (
    StageRecord,
    fmt,
    is_short,
    readable_name,
    short_name,
    truth_disagrees,
)
from vfgrasp_bt.app.tick_log import TickLog
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.calibration import travel_mm_per_closure_for
from vfgrasp_bt.core.camera_mount import camera_in_hand_of
from vfgrasp_bt.core.errors import DeviceError
from vfgrasp_bt.core.limits import Limits

log = logging.getLogger("vfgrasp.run")

TickHandler = Callable[[py_trees.trees.BehaviourTree], None]


def implicit_children(perception_settings: Any = None) -> list[py_trees.behaviour.Behaviour]:
    """The first children of every tree: sense, then perceive."""
    from behaviours.perceive import Perceive
    from behaviours.sense import Sense

    return [Sense(name="sense"), Perceive(name="perceive", settings=perception_settings)]


class Runner:
    """Runs one tree on one cell and writes one run folder."""

    def __init__(self, tree: py_trees.behaviour.Behaviour, cell: Cell, *, limits: Limits,
                 info: dict[str, Any], resolved_yaml: str = "", options: RunOptions | None = None,
                 implicit: list[py_trees.behaviour.Behaviour] | None = None,
                 visitors: Sequence[py_trees.visitors.VisitorBase] = (),
                 pre_tick_handlers: Sequence[TickHandler] = (), post_tick_handlers: Sequence[TickHandler] = ()):
        self.options = options or RunOptions()
        self.cell = cell
        self.limits = limits
        self.info = info
        self.resolved_yaml = resolved_yaml
        self.tree = tree
        kids = implicit if implicit is not None else implicit_children(info.get("perception_settings"))
        self.root = py_trees.composites.Sequence("root", memory=False, children=[*kids, tree])
        self.bt = py_trees.trees.BehaviourTree(self.root)
        self.steps = StepVisitor(kids[0], next((k for k in kids[1:] if getattr(k, "tag", "") == "perceive"), None))
        self.bt.add_visitor(self.steps)
        for v in visitors:
            self.bt.add_visitor(v)
        for h in pre_tick_handlers:
            self.bt.add_pre_tick_handler(h)
        for h in post_tick_handlers:
            self.bt.add_post_tick_handler(h)
        if self.options.tree_view:
            from vfgrasp_bt.app.tree_view import TreeView

            self.bt.add_post_tick_handler(TreeView())
        self.hand = GuardedHand(cell.hand, limits, cell.clock, cell.force)
        self.arm = GuardedArm(cell.arm, limits)
        self.camera = TimedCamera(cell.camera)
        self.view = replace(cell.for_behaviours(), hand=self.hand, arm=self.arm, camera=self.camera)
        self.stages: dict[int, StageRecord] = {}
        self.events: list[dict[str, Any]] = []
        self.series: dict[str, list[tuple[float, Any]]] = {}
        self.cycles = CycleTimes()
        self._stop: str | None = None
        self._last_tip: str = ""
        self._last_msg: str = ""
        self._last_say_s = -1e9
        self._last_summary_wall = 0.0
        self._started_unix_s = time.time()
        self._t0: float | None = None
        self.ticks = 0
        self.run_dir: Path | None = None
        self.live: Any = None

    # output ----------------------------------------------------------------------------------
    def say(self, text: str) -> None:
        if not self.options.quiet:
            log.info(text)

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
        record.event(payload, "warning" if ev.kind == "failure" else "info")
        if ev.kind != "failure":  # a failure is said once, in the summary's first line
            values = ", ".join(f"{k}={fmt(v)}" for k, v in ev.values.items() if is_short(v))
            self.say(f"[{ev.time_s:7.2f} s] {readable_name(ev.stage)}: {ev.kind} {ev.message}"
                     f"{f' ({values})' if values else ''}")
        record.update_summary(self._summary("running", "", "", ev.time_s))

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
        return record.image(f"{record.queued_images:03d}_{safe}.png", image)

    def _series(self, now_s: float) -> None:
        """The values the plots need (IfG, forces), kept in memory."""
        storage = py_trees.blackboard.Blackboard.storage
        force = storage.get(K.FORCE_N)
        if force is not None:
            self.series.setdefault("force_n", []).append((now_s, dict(force)))
        ifg = storage.get(K.IFG)
        if ifg is not None:
            self.series.setdefault("ifg", []).append((now_s, ifg))
        target = storage.get(K.FORCE_TARGET)
        if target is not None:
            self.series.setdefault("force_target_n", []).append((now_s, dict(target)))

    def _cycle(self, ticked_ns: int, acted_ns: int) -> dict[str, Any] | None:
        arrived, sensed = self.camera.arrived_ns, self.steps.sensed_ns
        self.camera.arrived_ns = None
        if arrived is None or sensed is None:
            return None
        perceived = self.steps.perceived_ns if self.steps.perceived_ns is not None else sensed
        frame = py_trees.blackboard.Blackboard.storage.get(K.CAMERA_FRAME)
        out: dict[str, Any] = self.cycles.add(arrived, sensed, perceived, ticked_ns, acted_ns,
                                              frame.timestamp_s if frame is not None else None)
        period = self.cycles.period_ms()
        out["overrun"] = period > 0 and out["total"] > period
        return out

    def _progress(self, now_s: float, record: RunRecord) -> None:
        """A line when the running stage changes, and at most once per `progress_period_s` of cell
        time while it runs, when its feedback (e.g. the grasp indices) has changed; the interim
        summary when the stage changes or `summary_period_s` of wall time has passed."""
        tip = self.tree.tip()
        name = tip.name if tip is not None else ""
        msg = tip.feedback_message if tip is not None else ""
        changed = name != self._last_tip
        periodic = msg != self._last_msg and now_s - self._last_say_s >= self.options.progress_period_s
        if changed or periodic:
            self._last_tip, self._last_msg, self._last_say_s = name, msg, now_s
            self.say(f"[{now_s:7.2f} s] {readable_name(name)}{f': {msg}' if msg else ''}")
        wall = time.perf_counter()
        if changed or wall - self._last_summary_wall >= self.options.summary_period_s:
            self._last_summary_wall = wall
            record.update_summary(self._summary("running", "", "", now_s))

    # the loop --------------------------------------------------------------------------------
    def _open_record(self) -> RunRecord:
        opts = self.options
        name = str(self.info.get("recipe", "run"))
        run_dir = claim_run_dir(opts.run_dir) if opts.run_dir is not None else create_run_dir(opts.runs_root, name)
        self.run_dir = run_dir
        clock = self.cell.clock.now()
        # log time = the wall clock when the cell clock read 0, plus cell time
        record = RunRecord(run_dir, opts.frames_every, opts.image_format,
                           epoch_ns=time.time_ns() - round(clock * 1e9))
        if self.resolved_yaml:
            record.write_text("recipe.resolved.yaml", self.resolved_yaml)
        metadata, attachments = run_metadata(self.info, self.cell, self.resolved_yaml)
        record.start(metadata, attachments)
        record.write_summary(self._summary("running", "", "", clock))
        if record.failure:  # the disk is full already: nothing has moved
            record.close(self._summary("record_error", record.failure, "", clock))
            record.check()
        return record

    def run(self) -> RunResult:
        opts = self.options
        try:
            record = self._open_record()
        except BaseException:
            self.cell.close()
            raise
        outcome, reason, error_text = "error", "", ""
        wall0 = time.perf_counter()
        safe_problems: list[str] = []
        with self._signals():
            try:
                if opts.live_port is not None:
                    self.live = LiveSink(opts.live_port)
                    record.publisher.add_sink(self.live)
                    log.info("live: in Foxglove, Open connection -> Foxglove WebSocket -> ws://127.0.0.1:%d "
                             "(layout: %s)", self.live.port, self.live.layout_path())
                # values left by an earlier run in this process (the py_trees blackboard is global)
                # must not leak into this one; the clients this tree registered stay
                py_trees.blackboard.Blackboard.storage.clear()
                self.view.connect()  # through the guards: the limits hold from connect
                self._t0 = self.cell.clock.now()
                self.bt.setup(cell=self.view)
                mount = camera_in_hand_of(self.cell.config or {})
                travel, _ = travel_mm_per_closure_for(self.cell.config or {})
                tick_log = TickLog(record, self.root, self.tree, self.hand, mount, travel)
                self.say(f"running {self.info.get('recipe', '?')} on cell {self.cell.name} -> {self.run_dir}")
                while True:
                    if self._stop:
                        raise StopRequested(self._stop)
                    self.bt.tick()
                    ticked = time.perf_counter_ns()
                    self.ticks += 1
                    self.cell.act()
                    cycle = self._cycle(ticked, time.perf_counter_ns())
                    now = self.cell.clock.now()
                    self._visit(now, record)
                    self._series(now)
                    tick_log.log(self.ticks, now, cycle)
                    record.check()
                    self._progress(now, record)
                    if self.tree.status == Status.SUCCESS:
                        outcome = "success"
                        break
                    if self.tree.status == Status.FAILURE:
                        outcome = "failure"
                        reason = self._failure_reason()
                        break
                    if self._stop:
                        raise StopRequested(self._stop)
                    if now - self._t0 > opts.timeout_s:
                        outcome, reason = "timeout", f"run timeout {opts.timeout_s:g} s reached"
                        break
            except StopRequested as e:
                outcome, reason = "interrupted", f"stopped by {e}"
            except KeyboardInterrupt:
                outcome, reason = "interrupted", "stopped by KeyboardInterrupt"
            except DeviceError as e:
                outcome, reason = "device_error", str(e)
            except RecordError as e:
                outcome, reason = "record_error", str(e)
            except LiveError as e:
                outcome, reason = "error", str(e)
            except Exception as e:  # noqa: BLE001 - any bug must still end in the safe state
                outcome, reason = "error", f"{type(e).__name__}: {e}"
                error_text = traceback.format_exc()
            finally:
                interrupted = self._interrupt_tree()
                safe_problems = self.view.make_safe(self.limits.max_current_ma)
                now = self.cell.clock.now()
                self._record_safe_state(record, now, safe_problems)
                try:
                    self._visit(now, record)
                except Exception:  # noqa: BLE001
                    pass
                summary = self._summary(outcome, reason, error_text, now, time.perf_counter() - wall0,
                                        safe_problems, interrupted, final=True)
                try:
                    summary["plots"] = self._plots(record)
                except Exception as e:  # noqa: BLE001 - a plot must never lose the record
                    summary["plots_error"] = str(e)
                if self.live is not None:
                    record.publisher.remove_sink(self.live)
                    self.live.close()
                record.close(summary)
                if record.failure and outcome != "record_error":
                    log.warning("run record: %s", record.failure)
                try:
                    from vfgrasp_bt.app.report_html import write_html

                    write_html(record.dir)
                except Exception as e:  # noqa: BLE001 - the record is complete without the page
                    log.warning("report.html not written: %s", e)
                self.cell.close()
        return RunResult(outcome, reason, record.dir, summary)

    def _record_safe_state(self, record: RunRecord, now: float, problems: list[str]) -> None:
        """The safe state as an event (events.jsonl, /events) and the hand state after it."""
        safe = self.cell.safe_state
        if problems:
            message = f"FAILED: {'; '.join(problems)}"
        else:
            message = f"arm stopped, hand {safe.hand} at {safe.current_ma:g} mA"
        try:
            record.event({"time_s": now, "stage": "runner", "kind": "safe_state", "message": message,
                          "values": {"applied": not problems, "hand": safe.hand, "current_ma": safe.current_ma}},
                         "error" if problems else "info")
            hand = self.cell.hand.state()
            record.publish("/hand/state", now, {"tick": self.ticks, "cell_time_s": now, **to_jsonable(hand)})
        except Exception as e:  # noqa: BLE001 - the safe state is applied; its record is best effort
            log.warning("could not record the hand state after the safe state: %s", e)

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

    def _summary(self, outcome: str, reason: str, error_text: str, now_s: float, wall_s: float | None = None,
                 safe_problems: Sequence[str] = (), interrupted: Sequence[str] = (),
                 final: bool = False) -> dict[str, Any]:
        """The run summary; before the end (`final` False) an interim one: outcome "running", no
        ground truth or cycle series (the process id tells `vfgrasp runs` whether it still runs)."""
        truth = None
        if final and self.cell.truth is not None:
            try:
                truth = self.cell.truth.ground_truth()
            except Exception as e:  # noqa: BLE001
                truth = {"error": str(e)}
        decisions = [e for e in self.events if e["kind"] not in ("failure",)]
        t0 = self._t0 if self._t0 is not None else now_s
        out = {
            **{k: v for k, v in self.info.items() if k != "perception_settings"},
            "cell": self.cell.name,
            # where the eye-in-hand camera sat (a replay of this run measures in the same hand frame)
            "camera_in_hand": (self.cell.config or {}).get("camera_in_hand"),
            "outcome": outcome,
            "failure_reason": reason,
            "error_traceback": error_text or None,
            "cell_time_s": round(now_s - t0, 4),
            "wall_time_s": round(wall_s if wall_s is not None else time.time() - self._started_unix_s, 3),
            "ticks": self.ticks,
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "started_at_unix_s": self._started_unix_s,
            "stages": [{**vars(s), "name": readable_name(s.path)} for s in self.stages.values()],
            "decisions": decisions,
            "failures": [e for e in self.events if e["kind"] == "failure"],
            "limit_clamps": {"hand": dict(self.hand.clamps), "arm": dict(self.arm.clamps)},
        }
        if not final:
            return out
        summary = self.cycles.summary()
        summary["series_ms"] = {k: [round(v, 4) for v in vs] for k, vs in summary["series_ms"].items()}
        return {**out,
                "interrupted_behaviours": list(interrupted),
                "safe_state": {"applied": not safe_problems, "problems": list(safe_problems),
                               "hand": self.cell.safe_state.hand,
                               "current_ma": self.cell.safe_current_ma(self.limits.max_current_ma)},
                "cycle_timing": summary,
                "ground_truth": truth,
                "ground_truth_disagrees": truth_disagrees(outcome, truth,
                                                          placed=any(e["kind"] == "placed" for e in decisions))}

    def _plots(self, record: RunRecord) -> list[str]:
        from vfgrasp_bt.app.report import run_plots

        return run_plots(record.dir, self.series, self.events)



def run_recipe(recipe: Any, cell: Cell, options: RunOptions | None = None, registry: Any = None, *,
               visitors: Sequence[py_trees.visitors.VisitorBase] = (), pre_tick_handlers: Sequence[TickHandler] = (),
               post_tick_handlers: Sequence[TickHandler] = ()) -> RunResult:
    """Build a loaded recipe's tree and run it on `cell`. `visitors` and the tick handlers are
    added to the run's `py_trees.trees.BehaviourTree` (a handler receives the tree)."""
    from vfgrasp_bt.app.recipe.builder import build_tree

    tree = build_tree(recipe, registry)
    info = {"recipe": recipe.name, "recipe_path": str(recipe.path), "recipe_sha256": recipe.sha256,
            "object": dict(recipe.object or {}), "perception_settings": recipe.perception}
    return Runner(tree, cell, limits=recipe.limits, info=info, resolved_yaml=recipe.resolved_yaml(),
                  options=options, visitors=visitors, pre_tick_handlers=pre_tick_handlers,
                  post_tick_handlers=post_tick_handlers).run()
