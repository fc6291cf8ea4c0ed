"""Pictures for run folders: IfG1-4 over time with thresholds and the decision; the measured force
(and the servo target, when there is one); the stiffness probe; the benches' stiffness summary."""

from __future__ import annotations

from pathlib import Path
from typing import Any

INDEX_NAMES = ("ifg1", "ifg2", "ifg3", "ifg4")


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt: Any, fig: Any, path: Path) -> Path:
    """Lay out, write the PNG (making its folder) and free the figure."""
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _get(obj: Any, name: str) -> Any:
    if isinstance(obj, dict):
        return obj.get(name)
    return getattr(obj, name, None)


def _units() -> dict[str, str]:
    """Each grasp index's unit, from the threshold declarations (px^2, px, mm, a share)."""
    from vfgrasp_bt.core.params import params_of
    from vfgrasp_bt.core.perception.ifg import IfGThresholds

    return {name: p.unit for name, p in params_of(IfGThresholds).items()}


def index_label(name: str) -> str:
    """A grasp index panel's y label: the index, its unit, the side of the threshold that stops."""
    unit = _units().get(name, "")
    shown = {"1": "share", "px^2": "px²"}.get(unit, unit)
    return f"{name.upper()} ({shown})\nsatisfied {'below' if name == 'ifg1' else 'above'}"


def robust_limits(values: list[float], keep: list[float], clip_percentile: float = 95.0) -> tuple[float, float]:
    """Y limits that show most `values` and every value in `keep` (threshold, decision): the top
    at the `clip_percentile` of the values, so a first-frame spike does not flatten the rest."""
    import numpy as np

    data = np.asarray(values, dtype=float)
    lo = min([float(np.min(data)), *keep]) if data.size else min(keep or [0.0])
    hi = max([float(np.percentile(data, clip_percentile)), *keep]) if data.size else max(keep or [1.0])
    if hi <= lo:
        hi = lo + (abs(lo) or 1.0)
    pad = 0.12 * (hi - lo)
    return lo - pad, hi + pad


def plot_ifg(series: list[tuple[float, Any]], decision: dict[str, Any] | None, path: Path) -> Path:
    """One panel per index: its value over time (with its unit), its threshold, the satisfied side,
    the decision. The y axis is clipped at the 95th percentile of the values (always showing the
    threshold): IfG1 is large on the first squeeze frames, and its threshold is a hundredth of that;
    clipped points sit on the top edge as triangles, the legend gives the largest."""
    plt = _plt()
    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    times = [t for t, _ in series]
    thresholds = (decision or {}).get("values", {}).get("thresholds") or {}
    if not thresholds and series:
        thresholds = _get(series[-1][1], "thresholds") or {}
    fired = (decision or {}).get("values", {}).get("index")
    t_dec = (decision or {}).get("time_s")
    value = (decision or {}).get("values", {}).get("value")
    for ax, name in zip(axes, INDEX_NAMES, strict=True):
        vals = [_get(v, name) for _, v in series]
        pts = [(t, float(x)) for t, x in zip(times, vals, strict=True) if x is not None]
        th = _get(thresholds, name)
        keep = [float(th)] if th is not None else []
        if name == fired and isinstance(value, (int, float)):
            keep.append(float(value))
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], lw=1.4, label=name.upper())
            lo, hi = robust_limits([p[1] for p in pts], keep)
            ax.set_ylim(lo, hi)
            over = [p for p in pts if p[1] > hi]
            if over:
                ax.plot([p[0] for p in over], [hi] * len(over), "^", color="tab:blue", ms=6, clip_on=False,
                        label=f"off scale (up to {max(p[1] for p in over):.3g})")
        if th is not None:
            ax.axhline(th, color="tab:red", ls="--", lw=1, label=f"threshold {th:g}")
        if t_dec is not None:
            ax.axvline(t_dec, color="k" if name == fired else "0.7", lw=1.2 if name == fired else 0.8)
            if name == fired and isinstance(value, (int, float)):
                # the deciding frame's value (the squeeze ends on it, so the series may stop a frame short)
                ax.plot([t_dec], [value], marker="*", ms=12, color="tab:red", ls="none",
                        label=f"decision {value:.3g}")
        ax.set_ylabel(index_label(name))
        if ax.get_legend_handles_labels()[0]:  # an index with no values and no threshold has nothing to label
            ax.legend(loc="upper left", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("cell time (s)")
    title = f"grasp indices during the squeeze; decision: {fired.upper()}" if fired else "grasp indices"
    fig.suptitle(title)
    return _save(plt, fig, path)


def run_plots(run_dir: Path, series: dict[str, list[tuple[float, Any]]], events: list[dict[str, Any]]) -> list[str]:
    """The plots of one run into `run_dir/images/`, as paths relative to `run_dir`: the grasp indices
    when a squeeze ran, the force whenever the cell measured one, the stiffness probe's curve."""
    images = Path(run_dir) / "images"
    out = []
    if series.get("ifg"):
        decision = next((e for e in reversed(events) if e["kind"] == "grasp_complete"), None)
        out.append(plot_ifg(series["ifg"], decision, images / "ifg.png"))
    if series.get("force_n"):
        out.append(plot_force(series["force_n"], series.get("force_target_n") or [], images / "force.png"))
    probe = next((e for e in reversed(events) if e["kind"] in ("stiffness", "stiffness_refused")
                  and e["values"].get("curve")), None)
    if probe is not None:
        out.append(plot_stiffness(probe, images / "stiffness.png"))
    return [str(Path(p).relative_to(run_dir)) for p in out]


def plot_force(force: list[tuple[float, dict[str, float]]], target: list[tuple[float, dict[str, float]]],
               path: Path) -> Path:
    """Measured contact force per finger over time, and the servo target when one was set."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4))
    for finger, colour in (("left", "tab:blue"), ("right", "tab:orange")):
        ax.plot([t for t, f in force], [f.get(finger, float("nan")) for _, f in force], color=colour,
                lw=1.2, label=f"{finger} measured")
        if target:
            ax.plot([t for t, f in target], [f.get(finger, float("nan")) for _, f in target], color=colour,
                    ls="--", lw=1, label=f"{finger} target")
    ax.set_xlabel("cell time (s)")
    ax.set_ylabel("contact force (N)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(plt, fig, path)


TIMING_STEPS = ("read", "perceive", "tick", "act")


def plot_cycle_timing(timing: dict[str, Any], path: Path) -> Path:
    """Each control cycle's time by step (read, perceive, tick, act: stacked) and in all, against
    the camera period, the time one cycle has before the next frame."""
    plt = _plt()
    series = timing.get("series_ms") or {}
    period = timing.get("period_ms")
    fig, ax = plt.subplots(figsize=(9, 3.8))
    steps = [s for s in TIMING_STEPS if series.get(s)]
    n = max((len(series[s]) for s in steps), default=0)
    cycles = list(range(1, n + 1))
    if steps:
        ax.stackplot(cycles, *[list(series[s]) + [0.0] * (n - len(series[s])) for s in steps], labels=steps,
                     alpha=0.8, linewidth=0)
    if series.get("total"):
        ax.plot(range(1, len(series["total"]) + 1), series["total"], color="black", lw=0.8, label="total")
    if isinstance(period, (int, float)):
        ax.axhline(period, color="tab:red", ls="--", lw=1.2, label=f"camera period {period:g} ms")
    overruns = timing.get("overruns")
    title = f"{timing.get('cycles', n)} cycles"
    if overruns is not None:
        title += f", {overruns} over the camera period"
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("cycle")
    ax.set_ylabel("time per cycle (ms)")
    ax.set_xlim(1, max(n, 2))
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=8, ncol=3)
    return _save(plt, fig, path)


def plot_stiffness(probe: dict[str, Any], path: Path) -> Path:
    """The stiffness probe: force against deformation, the samples the fit used (filled) and the
    rest (hollow), the Hooke's-law line, and the result or the reason the fit was refused."""
    plt = _plt()
    values = probe.get("values") or {}
    curve = values.get("curve") or []
    fig, ax = plt.subplots(figsize=(6, 4))
    used = [(d, f) for d, f, k in curve if k]
    unused = [(d, f) for d, f, k in curve if not k]
    if used:  # the approach before the load can be tens of mm: show only what is near the fit
        lo, hi = min(d for d, _ in used), max(d for d, _ in used)
        unused = [(d, f) for d, f in unused if d >= lo - max(hi - lo, 0.5)]
    if unused:
        ax.plot([d for d, _ in unused], [f for _, f in unused], "o", mfc="none", color="tab:gray",
                label="not fitted (before the load)")
    if used:
        ax.plot([d for d, _ in used], [f for _, f in used], "o", color="tab:blue", label="fitted")
    k, offset = values.get("measured_n_per_mm"), values.get("offset_n")
    if probe.get("kind") == "stiffness" and used and k is not None and offset is not None:
        lo, hi = min(d for d, _ in used), max(d for d, _ in used)
        label = f"F = {k:.3g} d {'+' if offset >= 0 else '-'} {abs(offset):.3g}  (R^2 {values.get('r2', 0):.3f})"
        ax.plot([lo, hi], [k * lo + offset, k * hi + offset], "-", color="tab:red", lw=1.5, label=label)
        bound = "at least " if values.get("bound") else ""
        title = (f"{values.get('klass')}: k {bound}{values.get('stiffness_n_per_mm', k):.3g} N/mm, "
                 f"E ~ {values.get('modulus_pa', 0):.3g} Pa")
    else:
        title = "refused: " + str(probe.get("message", ""))
    ax.set_title(title if len(title) <= 90 else title[:87] + "...", fontsize=9)
    ax.set_xlabel("deformation (mm)")
    ax.set_ylabel("mean pad force (N)")
    ax.grid(alpha=0.3)
    if curve:
        ax.legend(fontsize=8)
    return _save(plt, fig, path)


def plot_stiffness_bench(rows: list[dict[str, Any]], max_spread: float, path: Path) -> Path:
    """`vfgrasp bench stiffness`: each probe's effective modulus per object (objects in the
    catalogue's order of Young's modulus, rigid ones last), the catalogue value (a cross), a lower
    bound drawn as a triangle, a refused probe as a mark at the bottom, and the band of the allowed
    spread around each object's smallest estimate."""
    import math

    plt = _plt()
    names = list(dict.fromkeys(r["object"] for r in rows))
    true = {n: next(float(r["true_modulus_pa"]) for r in rows if r["object"] == n) for n in names}
    names.sort(key=lambda n: (true[n], n))
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(names) + 2.0), 4.5))
    estimates = [float(r["modulus_pa"]) for r in rows if r.get("modulus_pa")]
    floor = min(estimates + [v for v in true.values() if math.isfinite(v)] or [1.0]) / 3.0
    for i, n in enumerate(names):
        mine = [r for r in rows if r["object"] == n]
        done = [r for r in mine if r.get("modulus_pa")]
        es = [float(r["modulus_pa"]) for r in done]
        xs = [i + 0.25 * (j / max(1, len(mine) - 1) - 0.5) for j in range(len(mine))]
        for x, r in zip(xs, mine, strict=True):
            if r.get("modulus_pa"):
                ax.plot(x, float(r["modulus_pa"]), "^" if r.get("bound") else "o", color="tab:blue", ms=6,
                        mfc="none" if r.get("bound") else "tab:blue")
            else:
                ax.plot(x, floor, "x", color="tab:red", ms=6)
        if es:
            lo = min(es)
            ok = max(es) <= lo * (1.0 + max_spread)
            ax.fill_between([i - 0.3, i + 0.3], lo, lo * (1.0 + max_spread), color="tab:green" if ok else "tab:orange",
                            alpha=0.2, lw=0)
        if math.isfinite(true[n]):
            ax.plot(i, true[n], "+", color="black", ms=12, mew=2)
    ax.set_yscale("log")
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels([n if math.isfinite(true[n]) else f"{n}\n(rigid)" for n in names], fontsize=8,
                       rotation=30, ha="right")
    ax.set_ylabel("effective modulus (Pa)")
    ax.set_title(f"stiffness probe per seed (dots; triangles: lower bounds; x: refused); + catalogue E; "
                 f"band: {100 * max_spread:.0f} % spread", fontsize=9)
    ax.grid(alpha=0.3, which="both", axis="y")
    return _save(plt, fig, path)
