"""`report.html` for a run folder: outcome, ground truth, stages, the event timeline with the
overlay pictures, and the plots, for people who would rather look than read JSON."""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any

_STYLE = """
body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#222;max-width:1100px}
h1{font-size:20px} h2{font-size:16px;margin-top:28px;border-bottom:1px solid #ddd}
table{border-collapse:collapse} td,th{padding:3px 10px;border-bottom:1px solid #eee;text-align:left;
vertical-align:top} th{background:#f6f6f6} .ok{color:#1a7f37} .bad{color:#cf222e} .muted{color:#777}
img.thumb{width:212px;border:1px solid #ccc} img.plot{max-width:100%;border:1px solid #ddd}
code{background:#f3f3f3;padding:0 3px}
"""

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


def render_html(summary: dict[str, Any]) -> str:
    """The page for one run summary (paths of pictures relative to the run folder)."""
    from vfgrasp_bt.app.run_summary import readable_name

    outcome = str(summary.get("outcome", "?"))
    cls = "ok" if outcome in _GOOD else "bad"
    parts = [f"<!doctype html><meta charset='utf-8'><title>{_e(summary.get('recipe'))}: {_e(outcome)}</title>",
             f"<style>{_STYLE}</style>",
             f"<h1>{_e(summary.get('recipe'))} on {_e(summary.get('cell'))}: "
             f"<span class='{cls}'>{_e(outcome.upper())}</span></h1>"]
    if summary.get("failure_reason"):
        parts.append(f"<p class='bad'>{_e(summary['failure_reason'])}</p>")
    facts = [("recipe file", summary.get("recipe_path")), ("recipe sha256", summary.get("recipe_sha256")),
             ("object", summary.get("object")), ("cell time (s)", summary.get("cell_time_s")),
             ("wall time (s)", summary.get("wall_time_s")), ("ticks", summary.get("ticks"))]
    parts.append("<table>" + _rows([(k, v) for k, v in facts if v not in (None, {}, "")]) + "</table>")
    truth = summary.get("ground_truth")
    if truth:
        keys = ("lifted", "dropped", "placed", "damaged", "damage", "peak_pad_force_n", "max_strain",
                "slip_mm", "instability_warnings")
        parts.append("<h2>Ground truth (simulated cell; the behaviours never see it)</h2>")
        parts.append("<table>" + _rows([(k, truth[k]) for k in keys if k in truth]) + "</table>")
    plots = summary.get("plots") or []
    if plots:
        parts.append("<h2>Plots</h2>")
        parts += [f"<p><img class='plot' src='{html.escape(p)}' alt='{html.escape(p)}'></p>" for p in plots]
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
            pic = (f"<a href='{html.escape(img)}'><img class='thumb' src='{html.escape(img)}'></a>" if img else "")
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


def write_html(run_dir: Path, summary: dict[str, Any] | None = None) -> Path:
    run_dir = Path(run_dir)
    if summary is None:
        summary = json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
    path = run_dir / "report.html"
    path.write_text(render_html(summary), encoding="utf-8")
    return path
