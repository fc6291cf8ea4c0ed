"""What a sweep's rows say: success, damage and drop rates per parameter value (per quarter of a random
range) and per item, as data, a text table and a picture."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.sweep.spec import Parameter, Study

RATES = ("success", "damage", "drop")
BINS = 4


def rates(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """How many rows, and the share that succeeded, damaged the item and dropped it."""
    n = len(rows)
    share = (lambda key: sum(bool(r.get(key)) for r in rows) / n) if n else (lambda key: None)
    return {"runs": n, "success": share("success"), "damage": share("damaged"), "drop": share("dropped")}


def value_label(value: Any) -> str:
    """A parameter value as a group label: a number to 6 significant digits, text as is, others as JSON."""
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, str):
        return value
    return json.dumps(value, default=str)


def _groups(p: Parameter, rows: Sequence[Mapping[str, Any]]) -> dict[str, list[Mapping[str, Any]]]:
    """Rows by the value of `p`: each grid value (in spec order), or each quarter of a random range."""
    if p.kind != "random":
        groups: dict[str, list[Mapping[str, Any]]] = {value_label(v): [] for v in p.values}
        for r in rows:
            groups.setdefault(value_label(r["params"].get(p.path)), []).append(r)
        return groups
    width = (p.high - p.low) / BINS
    edges = [p.low + width * k for k in range(BINS)] + [p.high]
    labels = [f"{value_label(edges[k])}..{value_label(edges[k + 1])}" for k in range(BINS)]
    groups = {label: [] for label in labels}
    for r in rows:
        k = int((r["params"][p.path] - p.low) / width)
        groups[labels[min(BINS - 1, max(0, k))]].append(r)
    return groups


def summary(study: Study, rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The rates over all rows, per value of each parameter and per item."""
    return {
        "all": rates(rows),
        "params": {p.path: {"unit": p.unit, "kind": p.kind,
                            "values": [{"value": k, **rates(g)} for k, g in _groups(p, rows).items()]}
                   for p in study.parameters},
        "items": [{"item": i.label, **rates([r for r in rows if r.get("item") == i.label])} for i in study.items],
    }


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.0f} %"


def _blocks(s: Mapping[str, Any]) -> list[tuple[str, list[tuple[str, Mapping[str, Any]]]]]:
    """(heading, [(label, rates)]) per parameter (the heading with its unit) and for the items."""
    blocks = []
    for path, p in s["params"].items():
        unit = f" ({p['unit']})" if p["unit"] else ""
        blocks.append((f"{path}{unit}", [(v["value"], v) for v in p["values"]]))
    blocks.append(("item", [(i["item"], i) for i in s["items"]]))
    return blocks


def summary_text(s: Mapping[str, Any]) -> str:
    """The summary as a table: one block per parameter, one for the items, a total line."""
    blocks = _blocks(s)
    entries = [e for _, block in blocks for e in block]
    width = max([24, *(len(k) + 2 for k, _ in entries), *(len(h) for h, _ in blocks)])
    lines = [f"{'':{width}} {'runs':>5} {'success':>8} {'damage':>8} {'drop':>8}"]
    for head, block in blocks:
        lines.append(head)
        lines += [f"  {k:{width - 2}} {r['runs']:>5} {_pct(r['success']):>8} {_pct(r['damage']):>8} "
                  f"{_pct(r['drop']):>8}" for k, r in block]
    a = s["all"]
    lines.append(f"{'all':{width}} {a['runs']:>5} {_pct(a['success']):>8} {_pct(a['damage']):>8} {_pct(a['drop']):>8}")
    return "\n".join(lines)


def plot_summary(s: Mapping[str, Any], path: Path, title: str = "") -> Path:
    """One panel per parameter and one for the items: success, damage and drop rates per value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = _blocks(s)
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.6 * len(panels)), squeeze=False)
    colours = {"success": "tab:green", "damage": "tab:red", "drop": "tab:orange"}
    for ax, (name, groups) in zip(axes[:, 0], panels, strict=True):
        xs = range(len(groups))
        for j, key in enumerate(RATES):
            ax.bar([x + (j - 1) * 0.27 for x in xs], [100 * (g[key] or 0) for _, g in groups], width=0.27,
                   color=colours[key], label=key)
        ax.set_xticks(list(xs), [f"{label}\n({g['runs']})" for label, g in groups], fontsize=8)
        ax.set_ylim(0, 125)
        ax.set_yticks([0, 25, 50, 75, 100])
        ax.set_ylabel("% of runs")
        ax.set_title(name, fontsize=10)
    axes[0, 0].legend(fontsize=8, ncol=3, loc="upper center")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
