"""`vfgrasp sim objects [DIR]` (the catalogue, or a folder of object files, as a table), `vfgrasp sim
families` (the product families), `vfgrasp sim generate FAMILY --count N --seed S --out DIR` (object
files drawn from a family) and `vfgrasp sim snapshot OBJECT --out DIR` (colour PNG, depth colour
map, segmentation ground truth of the item between the open fingers)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from vfgrasp_bt.app.argtypes import non_negative_int, positive_int

LABEL_LEGEND = "0 background, 1 table, 2 hand, 3 object, 4 arm"


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sim", help="the simulated cell: object catalogue, product families, snapshots",
                       description="Tools for the MuJoCo simulated cell.")
    s = p.add_subparsers(dest="sim_command", metavar="SIM_COMMAND")
    o = s.add_parser("objects", help="list the object catalogue, or the object files in a folder")
    o.add_argument("dir", nargs="?", type=Path, help="a folder of object YAML files (default: the catalogue)")
    o.add_argument("--json", action="store_true", help="machine-readable output")
    o.set_defaults(func=run)
    f = s.add_parser("families", help="list the product families (drivers/sim/families/)")
    f.add_argument("--json", action="store_true", help="machine-readable output")
    f.set_defaults(func=run)
    g = s.add_parser("generate", help="write object files drawn from a product family",
                     description="Write COUNT object files drawn from a product family, named "
                                 "<family>_s<seed>_<k>; the same command writes the same bytes.")
    g.add_argument("family", help="family name (`vfgrasp sim families`) or a family YAML path")
    g.add_argument("--count", type=positive_int, default=10, help="how many items (default 10)")
    g.add_argument("--seed", type=non_negative_int, default=0, help="the draw's seed (default 0)")
    g.add_argument("--out", required=True, type=Path, help="folder for the object files")
    g.set_defaults(func=run)
    n = s.add_parser("snapshot", help="render one object between the open fingers")
    n.add_argument("object", help="catalogue name or object YAML path")
    n.add_argument("--out", required=True, type=Path, help="folder for the images")
    n.add_argument("--resolution", default="424x240", help="424x240 | 640x480 | 848x480")
    n.add_argument("--seed", type=int, default=0, help="placement seed")
    n.add_argument("--randomise", action="store_true",
                   help="domain randomisation for the seed (the cell config's amounts; the draws go to _truth.json)")
    n.add_argument("--z-mm", type=float, default=None,
                   help="grasp height of the TCP above the table (default: the item's mid-height)")
    n.set_defaults(func=run)
    p.set_defaults(func=lambda args: (p.print_help(), 1)[1])



def _objects(args: argparse.Namespace) -> int:
    from drivers.sim.catalogue import load_catalogue, load_directory

    specs = load_directory(args.dir) if args.dir is not None else load_catalogue()
    rows = []
    for s in specs:
        rows.append({
            "name": s.name, "shape": s.shape, "size_mm": list(s.size_mm), "mass_g": s.mass_g,
            "young_pa": s.young_pa, "friction": s.friction,
            "max_pad_force_n": s.damage.max_pad_force_n, "max_strain": s.damage.max_strain,
            "yield_strain": s.yield_strain, "colors": len(s.appearance.colors_bgr),
        })
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    width = max([16, *(len(r["name"]) for r in rows)])
    head = (f"{'name':<{width}} {'shape':<10} {'size mm':<14} {'mass g':>6} {'E Pa':>9} {'mu':>5} "
            f"{'max N':>6} {'max strain':>10} {'yield':>6}")
    print(head)
    print("-" * len(head))
    for r in rows:
        size = "x".join(f"{v:g}" for v in r["size_mm"])
        young = f"{r['young_pa']:.3g}" if r["young_pa"] is not None else "rigid"
        strain = f"{r['max_strain']:g}" if r["max_strain"] is not None else "-"
        yld = f"{r['yield_strain']:g}" if r["yield_strain"] is not None else "-"
        print(f"{r['name']:<{width}} {r['shape']:<10} {size:<14} {r['mass_g']:>6.4g} {young:>9} "
              f"{r['friction']:>5g} {r['max_pad_force_n']:>6g} {strain:>10} {yld:>6}")
    return 0


def _span(values: list[float] | None, fmt: str = "g") -> str:
    if values is None:
        return "-"
    lo, hi = values
    return f"{lo:{fmt}}" if lo == hi else f"{lo:{fmt}}-{hi:{fmt}}"


def _families(args: argparse.Namespace) -> int:
    from drivers.sim.family import describe, load_families

    rows = [describe(f) for f in load_families()]
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    head = (f"{'family':<14} {'shapes':<26} {'x mm':>7} {'y mm':>7} {'z mm':>7} {'mass g':>9} {'E Pa':>19} "
            f"{'mu':>9} {'max N':>7}")
    print(head)
    print("-" * len(head))
    for r in rows:
        sizes = [_span(r["size_mm"][a], ".0f") for a in "xyz"]
        young = _span(r["young_pa"], ".2g")
        young = young if not r["rigid"] else ("rigid" if young == "-" else f"{young}, rigid")
        print(f"{r['name']:<14} {','.join(r['shapes']):<26} {sizes[0]:>7} {sizes[1]:>7} {sizes[2]:>7} "
              f"{_span(r['mass_g'], '.0f'):>9} {young:>19} {_span(r['friction'], '.2g'):>9} "
              f"{_span(r['max_pad_force_n'], '.0f'):>7}")
        print(f"{'':<14} {r['description']}")
    return 0


def _generate(args: argparse.Namespace) -> int:
    from drivers.sim.family import load_family
    from drivers.sim.generate import generate, write_items

    family = load_family(args.family)
    items = generate(family, args.count, args.seed)
    paths = write_items(items, args.out)
    for item, path in zip(items, paths, strict=True):
        s = item.spec
        young = f"E {s.young_pa:.3g} Pa" if s.young_pa is not None else "rigid"
        size = "x".join(f"{v:g}" for v in s.size_mm)
        print(f"{path}  {s.shape} {size} mm, {s.mass_g:g} g, {young}, mu {s.friction:g}, "
              f"max {s.damage.max_pad_force_n:g} N")
    print(f"wrote {len(paths)} objects of the family '{family.name}' (seed {args.seed}) to {args.out}")
    return 0


def depth_colormap(depth_m: np.ndarray) -> np.ndarray:
    """Depth in metres -> BGR colour map (near warm, far cool), black where there is no depth."""
    import cv2

    valid = depth_m > 0
    out = np.zeros((*depth_m.shape, 3), dtype=np.uint8)
    if not np.any(valid):
        return out
    lo, hi = np.percentile(depth_m[valid], [1, 99])
    scaled = np.clip((depth_m - lo) / max(hi - lo, 1e-6), 0, 1)
    colored = cv2.applyColorMap((255 * (1 - scaled)).astype(np.uint8), cv2.COLORMAP_JET)
    out[valid] = colored[valid]
    return out


def _snapshot(args: argparse.Namespace) -> int:
    import cv2

    from drivers.cell import load_cell_config
    from drivers.sim.cell import make_sim_cell
    from drivers.sim.render import LABEL_COLORS_BGR
    from vfgrasp_bt.core.errors import CellConfigError, Location, Problem
    from vfgrasp_bt.core.types import Pose

    config = load_cell_config("sim")
    config["resolution"] = args.resolution
    try:
        cell = make_sim_cell(config, object=args.object, seed=args.seed, randomise=args.randomise or None)
    except CellConfigError as e:
        if any(p.key == "resolution" for p in e.problems):
            raise CellConfigError(Problem(Location("--resolution"), next(
                p.message for p in e.problems if p.key == "resolution"), key="resolution")) from None
        raise
    try:
        world = cell.truth.world  # type: ignore[union-attr]
        spec = world.spec
        z = args.z_mm if args.z_mm is not None else max(20.0, spec.height_mm / 2)
        cell.camera.start()
        here = cell.arm.pose()
        motion = cell.arm.move_to(Pose(here.x_mm, here.y_mm, z, here.r_deg), 200.0)
        while not motion.done():
            cell.camera.read(1.0)
        if motion.error:
            print(f"error: {motion.error}")
            return 2
        cell.feeder.request_object()
        for _ in range(10):
            frame = cell.camera.read(1.0)
        labels = world.segment()
        args.out.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(args.out / f"{spec.name}_color.png"), frame.color_bgr)
        cv2.imwrite(str(args.out / f"{spec.name}_depth.png"), depth_colormap(frame.depth_m()))
        cv2.imwrite(str(args.out / f"{spec.name}_depth16.png"), frame.depth)
        cv2.imwrite(str(args.out / f"{spec.name}_labels.png"), labels)
        seg = np.zeros((*labels.shape, 3), dtype=np.uint8)
        for label, color in LABEL_COLORS_BGR.items():
            seg[labels == label] = color
        cv2.imwrite(str(args.out / f"{spec.name}_segmentation.png"), seg)
        truth = cell.truth.ground_truth()  # type: ignore[union-attr]
        (args.out / f"{spec.name}_truth.json").write_text(json.dumps(truth, indent=2))
        print(f"wrote {args.out}/{spec.name}_{{color,depth,depth16,labels,segmentation}}.png and "
              f"_truth.json (labels: {LABEL_LEGEND}; depth16 in 0.1 mm units)")
    finally:
        cell.close()
    return 0


def run(args: argparse.Namespace) -> int:
    commands = {"objects": _objects, "families": _families, "generate": _generate, "snapshot": _snapshot}
    return commands[args.sim_command](args)
