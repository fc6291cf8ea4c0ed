"""`vfgrasp doctor --cell FILE`: probe the configured devices and say what is wrong.

Exit codes: 0 every device fine, 2 a device problem, 1 the cell config file is wrong.
"""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("doctor", help="probe a real cell's devices and report problems",
                       description="Probe each device of a hardware cell config (read-only) and print "
                                   "what was found and what is wrong.")
    p.add_argument("--cell", required=True, help="cell config YAML (kind: hardware)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from drivers.cell import load_cell_config
    from vfgrasp_bt.app.doctor import diagnose, format_reports

    config = load_cell_config(args.cell)
    reports = diagnose(config)
    print(f"cell {config.get('cell')} ({config.get('_path')})")
    print(format_reports(reports))
    return 0 if all(r.ok for r in reports) else 2
