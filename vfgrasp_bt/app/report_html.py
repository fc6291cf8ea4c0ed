"""`report.html` for a run folder: outcome, ground truth, the tree with its data flow, the plots
(grasp indices, force, stiffness, cycle timing), stages, the event timeline with the overlay
pictures, for people who would rather look than read JSON. Every picture opens full size on click.

The tree picture and the cycle-timing plot are drawn when the page is written (also by `vfgrasp
runs --html`): the tree from the recipe file when it is unchanged since the run (its includes give
the subtrees' names), else from the run's `recipe.resolved.yaml`.
"""

from __future__ import annotations

import hashlib
import html
import json
import logging
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)

_STYLE = """
body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#222;max-width:1200px}
h1{font-size:20px} h2{font-size:16px;margin-top:28px;border-bottom:1px solid #ddd}
table{border-collapse:collapse} td,th{padding:3px 10px;border-bottom:1px solid #eee;text-align:left;
vertical-align:top} th{background:#f6f6f6} .ok{color:#1a7f37} .bad{color:#cf222e} .muted{color:#777}
img.thumb{width:360px;border:1px solid #ccc} img.plot{max-width:100%;border:1px solid #ddd}
img.tree{max-width:100%;border:1px solid #ddd;background:#fff} a img:hover{border-color:#0969da}
code{background:#f3f3f3;padding:0 3px}
"""

TREE_PICTURE = "images/tree.svg"
TIMING_PLOT = "images/timing.png"

_GOOD = ("success",)


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, dict):
        return ", ".join(f"{k}: {_fmt(x)}" for k, x in v.items())
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


def _e(v: Any) -> str:
    return html.escape(_fmt(v))


def _rows(pairs: list[tuple[str, Any]]) -> str:
    return "".join(f"<tr><th>{html.escape(k)}</th><td>{_e(v)}</td></tr>" for k, v in pairs)


def _picture(src: str, cls: str, alt: str) -> str:
    """An image that opens full size on click."""
    s = html.escape(src)
    return f"<a href='{s}'><img class='{cls}' src='{s}' alt='{html.escape(alt)}'></a>"


def _timing_table(timing: dict[str, Any]) -> str:
    steps = timing.get("steps_ms") or {}
    rows = "".join(f"<tr><td>{_e(step)}</td><td>{_e(v.get('p50'))}</td><td>{_e(v.get('p95'))}</td>"
                   f"<td>{_e(v.get('max'))}</td></tr>" for step, v in steps.items() if isinstance(v, dict))
    return ("<table><tr><th>step</th><th>p50 (ms)</th><th>p95 (ms)</th><th>max (ms)</th></tr>" + rows + "</table>"
            if rows else "")


def render_html(summary: dict[str, Any], tree: str | None = None, timing_plot: str | None = None,
                notes: tuple[str, ...] = ()) -> str:
    """The page for one run summary (paths of pictures relative to the run folder); `tree` and
    `timing_plot` are the pictures `write_html` drew, `notes` why one could not be drawn."""
    from vfgrasp_bt.app.run_summary import readable_name

    outcome = str(summary.get("outcome", "?"))
    cls = "ok" if outcome in _GOOD else "bad"
    parts = [f"<!doctype html><meta charset='utf-8'><title>{_e(summary.get('recipe'))}: {_e(outcome)}</title>",
             "<link rel='icon' href='data:,'>",  # no favicon request
             f"<style>{_STYLE}</style>",
             f"<h1>{_e(summary.get('recipe'))} on {_e(summary.get('cell'))}: "
             f"<span class='{cls}'>{_e(outcome.upper())}</span></h1>"]
    if summary.get("failure_reason"):
        parts.append(f"<p class='bad'>{_e(summary['failure_reason'])}</p>")
    facts = [("recipe file", summary.get("recipe_path")), ("recipe sha256", summary.get("recipe_sha256")),
             ("object", summary.get("object")), ("cell time (s)", summary.get("cell_time_s")),
             ("wall time (s)", summary.get("wall_time_s")), ("ticks", summary.get("ticks"))]
    parts.append("<table>" + _rows([(k, v) for k, v in facts if v not in (None, {}, "")]) + "</table>")
    truth = summary.get("ground_truth") or {}
    keys = ("lifted", "dropped", "placed", "damaged", "damage", "peak_pad_force_n", "max_strain",
            "slip_mm", "instability_warnings")
    if any(k in truth for k in keys):
        parts.append("<h2>Ground truth (simulated cell; the behaviours never see it)</h2>")
        parts.append("<table>" + _rows([(k, truth[k]) for k in keys if k in truth]) + "</table>")
    if tree or notes:
        parts.append("<h2>Tree</h2>")
    if tree:
        parts.append("<p class='muted'>Each stage with the blackboard keys it reads (green) and writes (blue); "
                     "the frame, device states and observations every stage may read are left out.</p>")
        parts.append(f"<p>{_picture(tree, 'tree', 'the recipe tree and its data flow')}</p>")
    parts += [f"<p class='muted'>{_e(n)}</p>" for n in notes]
    plots = list(summary.get("plots") or [])
    timing = summary.get("cycle_timing")
    if plots or timing_plot:
        parts.append("<h2>Plots</h2>")
        parts += [f"<p>{_picture(p, 'plot', p)}</p>" for p in plots]
    if timing_plot and isinstance(timing, dict):
        parts.append("<h3>Cycle timing</h3>")
        parts.append(f"<p>{_picture(timing_plot, 'plot', 'time per control cycle by step')}</p>")
        parts.append(_timing_table(timing))
    stages = [s for s in summary.get("stages", []) if s.get("status") != "not run"]
    if stages:
        parts.append("<h2>Stages</h2><table><tr><th>stage</th><th>status</th><th>from (s)</th>"
                     "<th>took (s)</th><th>runs</th><th>last message</th></tr>")
        for s in stages:
            start, end = s.get("first_running_s"), s.get("ended_s")
            took = end - start if start is not None and end is not None else None
            scls = "ok" if s.get("status") == "success" else ("bad" if s.get("status") == "failure" else "")
            parts.append(f"<tr><td>{_e(s.get('name') or readable_name(s['path']))}</td>"
                         f"<td class='{scls}'>{_e(s.get('status'))}</td><td>{_e(start)}</td><td>{_e(took)}</td>"
                         f"<td>{_e(s.get('runs'))}</td><td class='muted'>{_e(s.get('message', ''))}</td></tr>")
        parts.append("</table>")
    events = sorted(summary.get("decisions", []) + summary.get("failures", []), key=lambda e: e.get("time_s", 0))
    if events:
        parts.append("<h2>Timeline</h2><table><tr><th>t (s)</th><th>stage</th><th>event</th><th>details</th>"
                     "<th>picture</th></tr>")
        for ev in events:
            img = ev.get("image")
            if img and img not in summary.get("images", [img]):  # queued, never written (the disk filled)
                img = None
            pic = _picture(img, "thumb", f"{ev.get('kind')} at {ev.get('time_s')} s") if img else ""
            kcls = "bad" if ev.get("kind") == "failure" else ""
            values = _e(ev.get("values") or "")
            parts.append(f"<tr><td>{_e(ev.get('time_s'))}</td><td>{_e(readable_name(ev.get('stage', '')))}</td>"
                         f"<td class='{kcls}'>{_e(ev.get('kind'))}</td>"
                         f"<td>{_e(ev.get('message', ''))}<br><span class='muted'>{values}</span></td>"
                         f"<td>{pic}</td></tr>")
        parts.append("</table>")
    clamps = summary.get("limit_clamps") or {}
    safe = summary.get("safe_state") or {}
    parts.append("<h2>Safety</h2><table>" + _rows([
        ("limit clamps (hand)", clamps.get("hand") or "none"), ("limit clamps (arm)", clamps.get("arm") or "none"),
        ("safe state applied", safe.get("applied")),
        ("safe state", f"{safe.get('hand')} at {safe.get('current_ma')} mA"),
        ("safe state problems", safe.get("problems") or "none"),
        ("interrupted behaviours", summary.get("interrupted_behaviours") or "none")]) + "</table>")
    parts.append("<p class='muted'>Files: <code>summary.json</code>, <code>events.jsonl</code>, "
                 "<code>log.mcap</code> (open in Foxglove, or <code>vfgrasp replay</code> this folder), "
                 "<code>recipe.resolved.yaml</code>.</p>")
    return "\n".join(parts) + "\n"


_TREE_CACHE: dict[str, bytes] = {}  # recipe hash -> SVG: a bench draws each recipe once per process


def _tree_svg(run_dir: Path, summary: dict[str, Any]) -> bytes:
    """The tree picture as SVG, from the recipe file when its hash is the run's, else from the
    resolved recipe the run folder holds."""
    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.render import dot_graph
    from vfgrasp_bt.core.errors import FileProblem

    recipe = None
    source = summary.get("recipe_path")
    if source and Path(source).is_file():
        try:
            recipe = load_recipe(source)
        except FileProblem:
            recipe = None
        if recipe is not None and recipe.sha256 != summary.get("recipe_sha256"):
            recipe = None
    if recipe is None:
        resolved = run_dir / "recipe.resolved.yaml"
        key = hashlib.sha256(resolved.read_bytes()).hexdigest()
        if key not in _TREE_CACHE:
            _TREE_CACHE[key] = dot_graph(load_recipe(resolved)).create(format="svg")
        return _TREE_CACHE[key]
    if recipe.sha256 not in _TREE_CACHE:
        _TREE_CACHE[recipe.sha256] = dot_graph(recipe).create(format="svg")
    return _TREE_CACHE[recipe.sha256]


def write_pictures(run_dir: Path, summary: dict[str, Any]) -> tuple[str | None, str | None, tuple[str, ...]]:
    """Draw the tree picture and the cycle-timing plot into `run_dir/images/`; returns their paths
    (None when not drawn) and a note for each picture that could not be drawn."""
    from vfgrasp_bt.app.recipe.render import dot_available
    from vfgrasp_bt.app.report import plot_cycle_timing

    notes: list[str] = []
    tree: str | None = None
    if not dot_available():
        notes.append("No tree picture: Graphviz's 'dot' program is not installed (apt-get install -y graphviz).")
    elif (run_dir / "recipe.resolved.yaml").is_file():
        try:
            (run_dir / "images").mkdir(exist_ok=True)
            (run_dir / TREE_PICTURE).write_bytes(_tree_svg(run_dir, summary))
            tree = TREE_PICTURE
        except Exception as e:  # noqa: BLE001 - the page is written without the picture
            log.warning("tree picture not drawn: %s", e)
            notes.append(f"No tree picture: {type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}")
    timing = summary.get("cycle_timing")
    timing_plot: str | None = None
    if isinstance(timing, dict) and timing.get("series_ms"):
        try:
            plot_cycle_timing(timing, run_dir / TIMING_PLOT)
            timing_plot = TIMING_PLOT
        except Exception as e:  # noqa: BLE001
            log.warning("cycle timing plot not drawn: %s", e)
            notes.append(f"No cycle timing plot: {e}")
    return tree, timing_plot, tuple(notes)


def write_html(run_dir: Path, summary: dict[str, Any] | None = None) -> Path:
    """Write `run_dir/report.html` (and the pictures it draws) for the run's summary."""
    run_dir = Path(run_dir)
    if summary is None:
        summary = json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
    tree, timing_plot, notes = write_pictures(run_dir, summary)
    path = run_dir / "report.html"
    path.write_text(render_html(summary, tree, timing_plot, notes), encoding="utf-8")
    return path
