"""`vfgrasp explain`: every effective parameter of a recipe with the file:line that set it.

Sections (limits, perception, params, object) come with what their `extends` chain overrode;
node parameters say whether they were written on the node, came through a `$` reference or a
subtree's `with:`, or are the behaviour's declared default.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from behaviours.registry import Registry, default_registry
from vfgrasp_bt.app.recipe.controls import CONTROLS
from vfgrasp_bt.app.recipe.spec import Origin, Overridden, Recipe, plain


@dataclass(frozen=True)
class Entry:
    key: str
    value: Any
    unit: str
    origin: Origin
    overridden: tuple[Overridden, ...] = ()


def entries(recipe: Recipe, registry: Registry | None = None) -> list[Entry]:
    reg = registry if registry is not None else default_registry()
    out = [Entry(s.key, plain(s.value), s.unit, s.origin, s.overridden) for s in recipe.settings]
    for node in recipe.nodes():
        decl = CONTROLS[node.tag].param_map() if node.tag in CONTROLS else (
            reg.get(node.tag).param_map() if reg.get(node.tag) else {})
        for k, v in node.params.items():
            unit = decl[k].unit if k in decl else ""
            out.append(Entry(f"{node.path}.{k}", plain(v), unit if unit != "1" else "",
                             node.origins.get(k, Origin(None, "default"))))
    return out


def _text(v: Any) -> str:
    """A value as a recipe writes it: null for None (a parameter not set: the stage's default)."""
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_text(x)}" for k, x in v.items()) + "}"
    return "null" if v is None else str(v)


def _value(e: Entry) -> str:
    text = _text(e.value)
    return f"{text} {e.unit}" if e.unit and e.unit != "1" else text


def as_text(recipe: Recipe, registry: Registry | None = None) -> str:
    rows = entries(recipe, registry)
    lines = [f"recipe {recipe.name} ({recipe.path}, sha256 {recipe.sha256[:12]})"]
    width = min(max((len(e.key) for e in rows), default=10), 60)
    vwidth = min(max((len(_value(e)) for e in rows), default=10), 40)
    for e in rows:
        line = f"  {e.key:<{width}}  {_value(e):<{vwidth}}  {e.origin}"
        for old in e.overridden:
            line += f"  (overrides {_text(old.value)} at {old.location})"
        lines.append(line.rstrip())
    return "\n".join(lines)


def as_json(recipe: Recipe, registry: Registry | None = None) -> dict[str, Any]:
    def loc(origin_loc: Any) -> dict[str, Any] | None:
        if origin_loc is None:
            return None
        return {"file": origin_loc.file, "line": origin_loc.line, "column": origin_loc.column}

    return {
        "recipe": recipe.name, "path": str(recipe.path), "sha256": recipe.sha256,
        "files": [str(f) for f in recipe.files],
        "parameters": [
            {"key": e.key, "value": e.value, "unit": e.unit, "origin": loc(e.origin.location),
             "default": e.origin.location is None, "note": e.origin.note if e.origin.note != "default" else "",
             "overridden": [{"value": o.value, "origin": loc(o.location)} for o in e.overridden]}
            for e in entries(recipe, registry)
        ],
    }
