"""Pictures for run folders: IfG1-4 over time with thresholds and the decision; force vs target."""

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


def plot_ifg(series: list[tuple[float, Any]], decision: dict[str, Any] | None, path: Path) -> Path:
    """One panel per index: its value over time, its threshold, the satisfied side, the decision."""
    plt = _plt()
    fig, axes = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    times = [t for t, _ in series]
    thresholds = (decision or {}).get("values", {}).get("thresholds") or {}
    if not thresholds and series:
        thresholds = _get(series[-1][1], "thresholds") or {}
    fired = (decision or {}).get("values", {}).get("index")
    t_dec = (decision or {}).get("time_s")
    for ax, name in zip(axes, INDEX_NAMES, strict=True):
        vals = [_get(v, name) for _, v in series]
        pts = [(t, x) for t, x in zip(times, vals, strict=True) if x is not None]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], lw=1.4, label=name.upper())
        th = _get(thresholds, name)
        if th is not None:
            ax.axhline(th, color="tab:red", ls="--", lw=1, label=f"threshold {th:g}")
        if t_dec is not None:
            ax.axvline(t_dec, color="k" if name == fired else "0.7", lw=1.2 if name == fired else 0.8)
            value = (decision or {}).get("values", {}).get("value")
            if name == fired and isinstance(value, (int, float)):
                # the deciding frame's value (the squeeze ends on it, so the series may stop a frame short)
                ax.plot([t_dec], [value], marker="*", ms=12, color="tab:red", ls="none",
                        label=f"decision {value:.3g}")
        side = "below" if name == "ifg1" else "above"
        ax.set_ylabel(f"{name.upper()}\n(satisfied {side})")
        if ax.get_legend_handles_labels()[0]:  # an index with no values and no threshold has nothing to label
            ax.legend(loc="upper left", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("cell time (s)")
    title = f"grasp indices during the squeeze; decision: {fired.upper()}" if fired else "grasp indices"
    fig.suptitle(title)
    return _save(plt, fig, path)


def plot_force(force: list[tuple[float, dict[str, float]]], target: list[tuple[float, dict[str, float]]],
               path: Path) -> Path:
    """Measured contact force per finger and the servo target over time."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4))
    for finger, colour in (("left", "tab:blue"), ("right", "tab:orange")):
        ax.plot([t for t, f in force], [f.get(finger, float("nan")) for _, f in force], color=colour,
                lw=1.2, label=f"{finger} measured")
        ax.plot([t for t, f in target], [f.get(finger, float("nan")) for _, f in target], color=colour,
                ls="--", lw=1, label=f"{finger} target")
    ax.set_xlabel("cell time (s)")
    ax.set_ylabel("contact force (N)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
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
