"""Recipe parameters that no node uses: an entry of the loaded file's `params:` that no `$name` of the
effective tree refers to (on a node or in a `with:`) changes nothing, so it is a mistake, most often
a renamed parameter; the near miss among the used names is suggested.

Only the loaded file's own entries are checked: a base file holds parameters for several trees. A tree
without any reference (a resolved recipe, which keeps its params as a record) is not checked, nor an
entry a misspelt reference was meant for (that reference is the mistake reported).
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from typing import Any

from vfgrasp_bt.app.recipe.context import Context
from vfgrasp_bt.app.recipe.refs import find_refs
from vfgrasp_bt.core.yamlsafe import LocDict


def referenced(tree: Any) -> set[str]:
    """The parameter names the `$` references in a raw tree refer to ('$pose.x_mm' -> 'pose')."""
    return {r[1:].split(".")[0] for r in find_refs(tree)}


def _alike(value: Any, other: Any) -> int:
    """How likely two parameter values are the same setting: 2 for mappings sharing a field or the
    same kind of scalar, 1 when either is null (the stage's default: could be anything), else 0."""
    if value is None or other is None:
        return 1
    if isinstance(value, Mapping) or isinstance(other, Mapping):
        return 2 if isinstance(value, Mapping) and isinstance(other, Mapping) and set(value) & set(other) else 0
    number = (int, float)
    if isinstance(value, number) and isinstance(other, number):
        return 2 if isinstance(value, bool) == isinstance(other, bool) else 0
    return 2 if type(value) is type(other) else 0


def near_miss(name: str, value: Any, used: Mapping[str, Any]) -> str:
    """' (did you mean 'x'?)' for the used parameter `name` was most likely meant as, or ''.

    A candidate is close in spelling or holds every word of `name` ('squeeze' ->
    'squeeze_thresholds') and its value could be the same setting (not a number for a mapping); one
    holding the words wins, then the more alike value, then the closer spelling."""
    words = set(name.split("_"))
    ranked = []
    for candidate, other in used.items():
        ratio = difflib.SequenceMatcher(None, name, candidate).ratio()
        contains = words <= set(candidate.split("_"))
        alike = _alike(value, other)
        if alike and (ratio >= 0.6 or contains):
            ranked.append((contains, alike, ratio, candidate))
    if not ranked:
        return ""
    return f" (did you mean '{max(ranked)[3]}'?)"


def check_unused_params(own: Any, tree: Any, params: Mapping[str, Any], ctx: Context) -> None:
    """Report every entry of `own` (the loaded file's `params:`) that `tree` never refers to."""
    if not isinstance(own, LocDict):
        return
    used = referenced(tree)
    if not used:
        return
    candidates = {u: params.get(u) for u in sorted(used)}
    # a misspelt reference is reported where it is written; the entry it was meant for counts as used
    meant = {m for u in used - set(params) for m in difflib.get_close_matches(u, list(params), n=1, cutoff=0.6)}
    for k in own:
        if str(k) not in used and str(k) not in meant:
            ctx.add(own.key_loc(k), f"params.{k}: not used by the tree"
                                    f"{near_miss(str(k), params.get(str(k)), candidates)}", key=f"params.{k}")
