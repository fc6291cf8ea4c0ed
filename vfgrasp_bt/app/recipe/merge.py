"""`extends:` deep merge with provenance: mappings merge key by key, anything else replaces.

The merged mapping keeps the YAML positions of the winning values (so later problems point at
the file that set them) and `history` records what each override replaced, for `vfgrasp explain`.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from vfgrasp_bt.app.recipe.spec import Overridden, plain
from vfgrasp_bt.core.errors import Location
from vfgrasp_bt.core.yamlsafe import LocDict, located_copy

History = dict[str, list[Overridden]]


def deep_merge(base: LocDict, top: LocDict, prefix: str, history: History) -> LocDict:
    """`top` merged over `base`; `prefix` names the section ('limits') for history keys."""
    out = located_copy(base)
    out.loc = top.loc
    for k, v in top.items():
        key = f"{prefix}.{k}"
        if k in out and isinstance(out[k], LocDict) and isinstance(v, LocDict):
            out[k] = deep_merge(out[k], v, key, history)
        else:
            if k in out:
                for leaf, (old, loc) in leaves(out[k], key, out.value_loc(k)):
                    history.setdefault(leaf if leaf != key else key, []).append(Overridden(plain(old), loc))
            out[k] = v
        out.key_locs[k], out.value_locs[k] = top.key_loc(k), top.value_loc(k)
    return out


def leaves(value: Any, key: str, loc: Location) -> Iterator[tuple[str, tuple[Any, Location]]]:
    """Every leaf (non-mapping value) under `value` with its dotted key and position."""
    if isinstance(value, LocDict) and value:
        for k, v in value.items():
            yield from leaves(v, f"{key}.{k}", value.value_loc(k))
    else:
        yield key, (value, loc)
