"""`vfgrasp calibrate force|hand --cell FILE`: calibrate a cell's force sensing.

`hand`: the hand's own stiffness, from closing on rigid items (`hand_trial`): the force
servo's plant gain (pad force per commanded closure) and the fingers' compliance in series with
an object during a stiffness probe (pad force per measured closure), with its spread over trials;
and, first, the fingertip travel per unit closure (`travel_trial`): the empty hand closes in steps
while the camera measures the gap between the pads (perception/pads), and the gap's change in mm
is fitted against the fingers' measured closure. Everything is written to
`calibration/<cell>.hand.yaml` beside the cell file, where the behaviours find it.

`force`: the Dynamixel-current force model per finger.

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
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vfgrasp_bt.core.errors import CellConfigError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("calibrate", help="calibrate a cell's sensors (force)",
                       description="Calibrate a cell's sensors. `force`: the current -> force model per finger.")
    p.add_argument("what", choices=("force", "hand"), help="what to calibrate: the current -> force model, "
                   "or the hand's own stiffness on rigid items")
    p.add_argument("--cell", default="sim", help="cell config: a name under drivers/cells/ or a path (default sim)")
    p.add_argument("--out", type=Path, help="calibration file to write (default: force_calibration.yaml beside "
                                            "the cell file, or in the current folder for built-in cells)")
    p.add_argument("--object", help="simulated cell: the calibration item(s), comma-separated (default toy_cake; "
                                    "hand: toy_cake,toy_cupcake, rigid)")
    p.add_argument("--trials", type=int, default=3, help="hand: trials per item (default 3)")
    p.add_argument("--pose", default="300,0,16,0",
                   help="hand: arm pose x,y,z,r (mm, deg) to calibrate at: the grasp pose (default 300,0,16,0)")
    p.add_argument("--steps", type=int, default=10, help="closure steps after contact (default 10)")
    p.add_argument("--step", type=float, default=0.004, help="closure per step (default 0.004)")
    p.add_argument("--settle-s", type=float, default=0.3, help="settling time per step (default 0.3 s)")
    p.add_argument("--current-ma", type=float, default=700.0, help="current limit during calibration (default 700)")
    p.add_argument("--reference", choices=("cell", "manual"), default="cell",
                   help="reference force: the cell's force source, or typed-in load-cell readings")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.what == "hand":
        return run_hand(args)
    from drivers import make_cell
    from drivers.cell import load_cell_config, resolve_cell_path
    from vfgrasp_bt.core.calibration import calibration_to_yaml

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
    from vfgrasp_bt.core.calibration import fit_current_calibration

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


HAND_WINDOW_N = (0.2, 1.0)
"""Pad-force window (N per finger) for the hand's slopes: the stiffness probe's range."""


def run_hand(args: argparse.Namespace) -> int:
    from drivers import make_cell
    from drivers.cell import load_cell_config
    from vfgrasp_bt.core.calibration import hand_calibration_path, hand_calibration_to_yaml
    from vfgrasp_bt.core.types import Pose

    config = load_cell_config(args.cell)
    file = str(config.get("_path", args.cell))
    try:
        pose = Pose(*(float(v) for v in args.pose.split(",")))
    except (TypeError, ValueError):
        raise CellConfigError.at(file, f"--pose must be x,y,z,r in mm and degrees, got {args.pose!r}") from None
    sim = config.get("kind") == "sim"
    items = (args.object or ("toy_cake,toy_cupcake" if sim else "")).split(",")
    if not sim and args.object:
        raise CellConfigError.at(file, "--object applies to the simulated cell only")
    travels: list[TravelFit] = []
    for k in range(args.trials):
        if sim:
            config["object"], config["seed"] = items[0] or "toy_cake", k  # never fed: the hand stays empty
        else:
            print("travel: the hand closes empty; keep the space between the pads clear", file=sys.stderr)
        cell = make_cell(config)
        try:
            travels.append(travel_trial(cell, pose, settle_s=args.settle_s, current_ma=args.current_ma))
        finally:
            cell.make_safe()
            cell.close()
        t = travels[-1]
        print(f"travel trial {k}: {t.travel_mm_per_closure:.1f} mm per unit closure (one finger), residual "
              f"{t.residual_mm:.2f} mm, {t.points} points over closure {t.closure_range[0]:.3f}.."
              f"{t.closure_range[1]:.3f}", file=sys.stderr)
    trials: list[HandTrial] = []
    for item in items:
        for k in range(args.trials):
            if sim:
                config["object"], config["seed"] = item, k
            cell = make_cell(config)
            if cell.force is None:
                raise CellConfigError.at(file, "this cell has no force source to calibrate the hand against")
            try:
                trials.append(hand_trial(cell, pose, step=args.step, settle_s=min(args.settle_s, 0.2),
                                         current_ma=args.current_ma))
            finally:
                cell.make_safe()
                cell.close()
            t = trials[-1]
            print(f"{item or 'item'} trial {k}: servo {t.servo_n_per_closure:.1f} N/closure, hand "
                  f"{t.hand_n_per_closure:.1f} N/closure (both fingers), {t.points} points", file=sys.stderr)
    cal = combine_hand_trials(trials, tuple(i for i in items if i), travels=travels)
    out = args.out or hand_calibration_path(config)
    if out is None:
        out = Path.cwd() / "hand_calibration.yaml"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(hand_calibration_to_yaml(cal, f"{cal.trials} trials on cell {config.get('cell')}"))
    print(f"servo {cal.servo_n_per_closure:.1f} N per unit commanded closure; hand {cal.hand_n_per_closure:.1f} N "
          f"per unit measured closure (both fingers), spread {100 * cal.spread:.0f} % over {cal.trials} trials")
    spread = max(t.travel_mm_per_closure for t in travels) / min(t.travel_mm_per_closure for t in travels) - 1.0
    print(f"fingertip travel {cal.travel_mm_per_closure:.1f} mm per unit closure (one finger), spread "
          f"{100 * spread:.1f} % over {len(travels)} trials")
    print(f"wrote {out}")
    return 0


@dataclass(frozen=True)
class HandTrial:
    servo_n_per_closure: float
    hand_n_per_closure: float
    points: int


def _start_trial(cell: Any, pose: Any, current_ma: float) -> None:
    """Connect, open the hand at `current_ma`, and move to `pose` (then settle 1 s) when given."""
    cell.connect()
    cell.camera.start()
    cell.hand.set_current_limit_ma(current_ma)
    cell.hand.open()
    if pose is not None:
        cell.arm.move_to(pose, 200.0)
        _settle(cell, 1.0)


def hand_trial(cell: Any, pose: Any = None, step: float = 0.004, settle_s: float = 0.15,
               current_ma: float = 700.0, window_n: tuple[float, float] = HAND_WINDOW_N,
               contact_n: float = 0.05, max_closure: float = 0.95) -> HandTrial:
    """One trial: close on the rigid item until it is felt, then step the commanded closure and
    record the pad force (mean of the fingers) against the commanded closure (one finger) and the
    measured closure (summed); least-squares slopes inside `window_n`."""
    import numpy as np

    hand = cell.hand
    fingers = tuple(hand.fingers)
    _start_trial(cell, pose, current_ma)
    if cell.feeder is not None:
        cell.feeder.request_object()
    _settle(cell, 0.3)
    c = 0.0
    while max(cell.force.read().values()) <= contact_n:
        if c >= max_closure:
            raise CellConfigError.at("calibration", f"no force up to closure {max_closure:g}: is the rigid item "
                                                    "between the pads?")
        c = min(max_closure, c + 0.005)
        hand.command(dict.fromkeys(fingers, c))
        _settle(cell, 2.0 / 30.0)
    rows = []
    while c < max_closure:
        force = cell.force.read()
        state = hand.state()
        f_mean = float(np.mean([force.get(f, 0.0) for f in fingers]))
        rows.append((c, sum(state.closure(f) for f in fingers), f_mean))
        if f_mean >= window_n[1]:
            break
        c = min(max_closure, c + step)
        hand.command(dict.fromkeys(fingers, c))
        _settle(cell, settle_s)
    hand.open()
    _settle(cell, 0.2)
    r = np.array(rows)
    keep = (r[:, 2] >= window_n[0]) & (r[:, 2] <= window_n[1])
    if int(keep.sum()) < 3:
        raise CellConfigError.at("calibration", f"only {int(keep.sum())} samples in the force window "
                                                f"{window_n[0]:g}-{window_n[1]:g} N: use a smaller --step")
    servo = float(np.polyfit(r[keep, 0], r[keep, 2], 1)[0])
    span = float(np.ptp(r[keep, 1]))
    hand_slope = float(np.polyfit(r[keep, 1], r[keep, 2], 1)[0]) if span > 1e-4 else 0.0
    return HandTrial(servo, max(0.0, hand_slope), int(keep.sum()))


def combine_hand_trials(trials: list[HandTrial], items: tuple[str, ...] = (),
                        window_n: tuple[float, float] = HAND_WINDOW_N, travels: Sequence[TravelFit] = ()) -> Any:
    """The median slopes over the trials and the spread (max/min - 1) of the hand's; the median
    fingertip travel of `travels` (None without travel trials)."""
    import numpy as np

    from vfgrasp_bt.core.calibration import HandCalibration

    servo = float(np.median([t.servo_n_per_closure for t in trials]))
    hands = [t.hand_n_per_closure for t in trials]
    if any(h <= 0 for h in hands):
        hand, spread = 0.0, 0.0  # no measurable finger travel on a rigid item: a rigid hand
    else:
        hand, spread = float(np.median(hands)), float(max(hands) / min(hands) - 1.0)
    travel = float(np.median([t.travel_mm_per_closure for t in travels])) if travels else None
    return HandCalibration(servo, hand, spread, window_n, len(trials), items, travel)


@dataclass(frozen=True)
class TravelFit:
    """Fingertip travel of one finger per unit closure, from the pads' gap in the image.

    `residual_mm`: rms of the gap about the fitted line; `closure_range`: one finger's measured
    closure over the fitted samples; `points`: samples fitted."""

    travel_mm_per_closure: float
    residual_mm: float
    points: int
    closure_range: tuple[float, float]


def fit_travel(closure_sum: Sequence[float], gap_mm: Sequence[float], min_points: int = 4,
               max_residual_share: float = 0.03) -> TravelFit:
    """Least squares gap = a - travel * (left + right closure): each finger's pad moves `travel`
    mm towards the other per unit of its closure. Refuses (CellConfigError) too few samples, a gap
    that does not shrink, or a residual above `max_residual_share` of the gap's change (the
    fingers met something, or the image lost the pads)."""
    import numpy as np

    x, y = np.asarray(closure_sum, dtype=float), np.asarray(gap_mm, dtype=float)
    if x.size < min_points:
        raise CellConfigError.at("calibration", f"travel: only {x.size} gap samples (need {min_points}): are "
                                                "both fingers in the camera's view?")
    slope, icpt = np.polyfit(x, y, 1)
    travel = -float(slope)
    change_mm = float(np.ptp(y))
    residual = float(np.sqrt(np.mean((y - (slope * x + icpt)) ** 2)))
    if travel <= 0 or change_mm <= 0:
        raise CellConfigError.at("calibration", "travel: the gap between the pads did not shrink as the fingers "
                                                "closed: is something between the pads?")
    if residual > max_residual_share * change_mm:
        raise CellConfigError.at("calibration", f"travel: the gap is not linear in the closure (residual "
                                                f"{residual:.2f} mm over a {change_mm:.1f} mm change): is "
                                                "something between the pads?")
    return TravelFit(travel, residual, int(x.size), (float(x.min()) / 2.0, float(x.max()) / 2.0))


def travel_trial(cell: Any, pose: Any = None, step: float = 0.025, settle_s: float = 0.3,
                 current_ma: float = 700.0, min_gap_mm: float = 15.0, max_closure: float = 0.6) -> TravelFit:
    """Close the empty hand in steps of `step` (both fingers); after each step settles, measure
    the pads' gap at the fingertips (perception/pads: the lowest rows where both are seen) in mm
    at the pads' depth, and the fingers' measured closures; stop before the gap falls under
    `min_gap_mm` (the pads must not meet); fit `fit_travel`."""
    from vfgrasp_bt.core.perception.pads import contact_rows, measure_pad_gap

    hand = cell.hand
    fingers = tuple(hand.fingers)
    _start_trial(cell, pose, current_ma)
    if pose is None:
        _settle(cell, 1.0)
    closure_sum: list[float] = []
    gaps: list[float] = []
    c = 0.0
    while c <= max_closure + 1e-9:
        hand.command(dict.fromkeys(fingers, c))
        _settle(cell, settle_s)
        frame = cell.camera.read(1.0)
        state = hand.state()
        split = float(frame.intrinsics.ppx)
        rows = contact_rows(frame.color_bgr, None, split)
        gap = None if rows is None else measure_pad_gap(frame, split, rows)
        if gap is None or gap.gap_mm is None:
            if not gaps:
                raise CellConfigError.at("calibration", "travel: the camera does not see both pads (with depth) "
                                                        "with the hand open")
            break
        if gap.gap_mm < min_gap_mm:
            break
        closure_sum.append(sum(state.closure(f) for f in fingers))
        gaps.append(gap.gap_mm)
        c += step
    hand.open()
    _settle(cell, 0.2)
    return fit_travel(closure_sum, gaps)
