"""`vfgrasp validate RECIPE...`: check recipes (globs such as 'trees/**/*.yaml' allowed) and list
every problem with file:line:column; exit 1 if any file is wrong."""

from __future__ import annotations

import argparse
import glob
import json
import sys
from pathlib import Path
from typing import Any

from vfgrasp_bt.app.recipe.paths import add_root_option
from vfgrasp_bt.core.errors import FileProblem, Problem

EXIT_OK, EXIT_USER = 0, 1


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="check recipes and list every problem",
                       description="Check recipe, base and subtree files before anything runs.")
    p.add_argument("recipes", nargs="+", metavar="RECIPE", help="recipe files or globs (trees/**/*.yaml)")
    add_root_option(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)


def expand(patterns: list[str]) -> tuple[list[Path], list[str]]:
    """Files for the arguments (globs expanded, order kept, duplicates dropped) and the patterns
    that matched nothing."""
    files: list[Path] = []
    empty: list[str] = []
    for pat in patterns:
        if any(c in pat for c in "*?["):
            found = sorted(Path(f) for f in glob.glob(pat, recursive=True) if Path(f).is_file())
            if not found:
                empty.append(pat)
            files.extend(found)
        else:
            files.append(Path(pat))
    seen: set[Path] = set()
    unique = []
    for f in files:
        try:
            key = f.resolve()
        except (OSError, RuntimeError, ValueError):  # a symlink loop, a NUL byte: the loader says so
            key = f
        if key not in seen:
            seen.add(key)
            unique.append(f)
    return unique, empty


def problem_json(p: Problem) -> dict[str, Any]:
    return {"file": p.location.file, "line": p.location.line, "column": p.location.column,
            "node_path": p.node_path, "key": p.key, "message": p.message, "text": str(p)}


def run(args: argparse.Namespace) -> int:
    from vfgrasp_bt.app.recipe.loader import validate_file

    files, empty = expand(args.recipes)
    results: list[dict[str, Any]] = []
    for pat in empty:
        results.append({"path": pat, "ok": False, "kind": "", "problems": [
            {"file": pat, "line": 0, "column": 0, "node_path": "", "key": "",
             "message": "no file matches this pattern", "text": f"{pat} no file matches this pattern"}]})
    for f in files:
        try:
            v = validate_file(f, roots=args.root)
        except FileProblem as e:
            results.append({"path": str(f), "ok": False, "kind": "", "problems": [problem_json(p) for p in e.problems],
                            "total": e.total})
            continue
        summary = {"recipe": f"recipe '{v.recipe.name}', {v.nodes} nodes" if v.recipe else "",
                   "subtree": f"subtree, {v.nodes} nodes", "base": "base (no tree, for extends)"}[v.kind]
        results.append({"path": str(f), "ok": True, "kind": v.kind, "summary": summary, "problems": []})
    ok = all(r["ok"] for r in results)
    if args.json:
        json.dump({"ok": ok, "files": results}, sys.stdout, indent=2)
        print()
    else:
        for r in results:
            if r["ok"]:
                print(f"{r['path']}: ok ({r['summary']})")
            for p in r["problems"]:
                print(f"error: {p['text']}", file=sys.stderr)
        bad = [r for r in results if not r["ok"]]
        if bad:
            n = sum(r.get("total", len(r["problems"])) for r in bad)
            print(f"{n} problem{'s' if n != 1 else ''} in {len(bad)} of {len(results)} "
                  f"file{'s' if len(results) != 1 else ''}", file=sys.stderr)
    return EXIT_OK if ok else EXIT_USER
