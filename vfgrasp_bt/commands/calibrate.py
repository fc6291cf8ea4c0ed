"""`vfgrasp calibrate force --cell FILE`: calibrate the Dynamixel-current force model per finger.

Procedure (the hand closes on a rigid calibration item held between the pads; the reference is
the cell's own force sensing: the simulated pads, a tactile sensor, or a load cell typed in):
1. open the hand and ask the feeder for the item (or the operator places it);
2. close both fingers slowly until the reference force passes the contact level;
3. step the closure further in small increments; after each step let it settle, then record the
   Present Current and the reference force per finger (`--steps`, `--step`);
4. open the hand; fit F = gain * (|I| - offset) per finger by least squares and state the
   residual (sigma, N), the deadband and the relative spread; write the YAML the cell's
   `force: {source: current, calibration: FILE}` reads.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vfgrasp_bt.errors import CellConfigError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("calibrate", help="calibrate a cell's sensors (force)",
                       description="Calibrate a cell's sensors. `force`: the current -> force model per finger.")
    p.add_argument("what", choices=("force",), help="what to calibrate")
    p.add_argument("--cell", default="sim", help="cell config: a name under drivers/cells/ or a path (default sim)")
    p.add_argument("--out", type=Path, help="calibration file to write (default: force_calibration.yaml beside "
                                            "the cell file, or in the current folder for built-in cells)")
    p.add_argument("--object", help="simulated cell: the calibration item (default toy_cake, rigid)")
    p.add_argument("--steps", type=int, default=10, help="closure steps after contact (default 10)")
    p.add_argument("--step", type=float, default=0.004, help="closure per step (default 0.004)")
    p.add_argument("--settle-s", type=float, default=0.3, help="settling time per step (default 0.3 s)")
    p.add_argument("--current-ma", type=float, default=700.0, help="current limit during calibration (default 700)")
    p.add_argument("--reference", choices=("cell", "manual"), default="cell",
                   help="reference force: the cell's force source, or typed-in load-cell readings")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from drivers import make_cell
    from drivers.cell import load_cell_config, resolve_cell_path
    from drivers.force import calibration_to_yaml

    config = load_cell_config(args.cell)
    if config.get("kind") == "sim":
        config["object"] = args.object or "toy_cake"
    elif args.object:
        raise CellConfigError.at(str(config.get("_path", args.cell)), "--object applies to the simulated cell only")
    cell = make_cell(config)
    reference: Callable[[], dict[str, float]]
    if args.reference == "manual":
        reference = _typed_reference(tuple(cell.hand.fingers))
    else:
        if cell.force is None:
            raise CellConfigError.at(str(config.get("_path", args.cell)),
                                     "this cell has no force source to calibrate against; use --reference manual")
        reference = cell.force.read
    try:
        cal, pairs = calibrate_force(cell, reference, steps=args.steps, step=args.step, settle_s=args.settle_s,
                                     current_ma=args.current_ma, progress=lambda s: print(s, file=sys.stderr))
    finally:
        cell.make_safe()
        cell.close()
    out = args.out
    if out is None:
        path = resolve_cell_path(args.cell)
        out = (path.parent if path.exists() and "drivers/cells" not in str(path) else Path.cwd()) / \
            "force_calibration.yaml"
    note = f"{len(pairs)} samples on cell {cell.name}; uncertainty = sigma_n + relative_sigma * force"
    out.write_text(calibration_to_yaml(cal, args.reference, note))
    for finger, c in cal.items():
        print(f"{finger}: F = {c.gain_n_per_ma:.4g} N/mA x (|I| - {c.offset_ma:.1f} mA), deadband "
              f"{c.deadband_ma:.1f} mA, uncertainty {c.sigma_n:.3f} N + {100 * c.relative_sigma:.1f} %, "
              f"{c.points} points over {c.range_ma[0]:.0f}..{c.range_ma[1]:.0f} mA")
    print(f"wrote {out}")
    return 0


def _typed_reference(fingers: tuple[str, ...]) -> Callable[[], dict[str, float]]:
    def read() -> dict[str, float]:
        out = {}
        for f in fingers:
            text = input(f"load cell reading for the {f} finger (N): ")
            try:
                out[f] = float(text)
            except ValueError:
                raise SystemExit(f"error: '{text}' is not a number of newtons") from None
        return out
    return read


def _settle(cell: Any, duration_s: float) -> None:
    t0 = cell.clock.now()
    while cell.clock.now() - t0 < duration_s:
        cell.camera.read(1.0)  # lockstep cells advance one frame per read; real cells just wait
        cell.act()


def calibrate_force(cell: Any, reference: Callable[[], dict[str, float]], steps: int = 10, step: float = 0.004,
                    settle_s: float = 0.3, current_ma: float = 700.0, contact_n: float = 0.2,
                    max_closure: float = 0.95, progress: Callable[[str], None] | None = None
                    ) -> tuple[dict[str, Any], list[tuple[str, float, float]]]:
    """Run the procedure on a connected-or-not cell; returns the fit per finger and the samples."""
    from drivers.force import fit_current_calibration

    say = progress or (lambda _s: None)
    hand = cell.hand
    fingers = tuple(hand.fingers)
    cell.connect()
    hand.set_current_limit_ma(current_ma)
    hand.open()
    _settle(cell, 0.5)
    if cell.feeder is not None:
        cell.feeder.request_object()
        _settle(cell, 0.3)
    closure = dict.fromkeys(fingers, 0.0)
    touched: dict[str, bool] = dict.fromkeys(fingers, False)
    say("closing until the reference force rises")
    while not all(touched.values()):
        force = reference()
        for f in fingers:
            if force.get(f, 0.0) > contact_n:
                touched[f] = True
            elif closure[f] < max_closure:
                closure[f] = min(max_closure, closure[f] + 0.01)
        if all(closure[f] >= max_closure for f in fingers if not touched[f]) and not all(touched.values()):
            missing = ", ".join(f for f in fingers if not touched[f])
            raise CellConfigError.at("calibration", f"no force on the {missing} finger up to closure "
                                                    f"{max_closure:g}: is the calibration item between the pads?")
        hand.command(closure)
        _settle(cell, 1.0 / 30.0)
    samples: list[tuple[str, float, float]] = []
    for k in range(steps + 1):
        _settle(cell, settle_s)
        force = reference()
        state = hand.state()
        for f in fingers:
            samples.append((f, float(state.fingers[f].current_ma), float(force.get(f, 0.0))))
        say(f"step {k}/{steps}: " + ", ".join(f"{f} {state.fingers[f].current_ma:.0f} mA {force.get(f, 0.0):.2f} N"
                                              for f in fingers))
        closure = {f: min(max_closure, closure[f] + step) for f in fingers}
        hand.command(closure)
    hand.open()
    _settle(cell, 0.3)
    cal = {f: fit_current_calibration([i for g, i, _ in samples if g == f], [n for g, _, n in samples if g == f],
                                      contact_n) for f in fingers}
    return cal, samples
