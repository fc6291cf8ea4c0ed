"""`vfgrasp bench sim [--json]`: wall time per simulated second of a grasp episode, per object and
resolution (camera rendering included, as a run sees it).

The episode: lower to the item's mid-height, feed it, close at a modest current, lift with a
shake, hold; `--seconds` simulated seconds at the cell's frame rate. What it should show: a 5 s
episode at 424x240 and 30 fps runs >= 4x faster than real time for rigid items, >= 1.5x for soft.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

RIGID_TARGET_X, SOFT_TARGET_X = 4.0, 1.5


def episode(object_name: str, resolution: str = "424x240", seconds: float = 5.0, fps: int = 30,
            seed: int = 0) -> dict[str, Any]:
    from drivers.cell import load_cell_config
    from drivers.sim.cell import make_sim_cell
    from vfgrasp_bt.core.lift_paths import lift_path
    from vfgrasp_bt.core.types import Pose

    config = load_cell_config("sim")
    config["resolution"] = resolution
    config["fps"] = fps
    t_build = time.perf_counter()
    cell = make_sim_cell(config, object=object_name, seed=seed)
    world = cell.truth.world  # type: ignore[union-attr]
    build_s = time.perf_counter() - t_build
    frames = round(seconds * fps)
    try:
        cell.camera.start()
        cell.camera.read(1.0)             # first render: GL context set-up, not timed
        t0 = time.perf_counter()
        t_sim0 = cell.clock.now()
        here = cell.arm.pose()
        grasp = Pose(here.x_mm, here.y_mm, max(20.0, world.spec.height_mm / 2), 0.0)
        cell.arm.move_to(grasp, 200.0)
        fed = closing = False
        path: list = []
        motion = None
        closure = 0.0
        cell.hand.set_current_limit_ma(300.0)
        for _ in range(frames - 1):
            cell.camera.read(1.0)
            if not fed and not world.arm_moving:
                cell.feeder.request_object()
                fed = True
                closing = True
            elif closing:
                closure = min(1.0, closure + 0.03)
                cell.hand.command({"left": closure, "right": closure})
                touching = world.truth.touching
                if all(touching.values()) or closure >= 1.0:
                    closing = False
                    cell.hand.command({f: min(1.0, cell.hand.state().closure(f) + 0.1)
                                       for f in cell.hand.fingers})
                    path = lift_path(grasp, grasp.offset(dz_mm=80.0), "shake", max_speed_mm_s=300.0,
                                     max_accel_mm_s2=5000.0, lift_mm=40.0)
            elif path and (motion is None or motion.done()):
                w = path.pop(0)
                motion = cell.arm.move_to(w.pose, w.speed_mm_s, w.accel_mm_s2)
            cell.act()
        wall_s = time.perf_counter() - t0
        sim_s = cell.clock.now() - t_sim0
        truth = cell.truth.ground_truth()  # type: ignore[union-attr]
    finally:
        cell.close()
    return {
        "object": object_name, "soft": bool(world.spec.soft), "resolution": resolution, "fps": fps,
        "sim_s": round(sim_s, 4), "wall_s": round(wall_s, 4),
        "wall_per_sim_s": round(wall_s / sim_s, 4), "realtime_x": round(sim_s / wall_s, 2),
        "build_s": round(build_s, 4), "frames": frames,
        "lifted": truth.get("lifted"), "held": truth.get("held"),
        "warnings": truth.get("instability_warnings"),
    }


def main(argv: list[str] | None = None) -> int:
    from drivers.sim.catalogue import object_names

    p = argparse.ArgumentParser(prog="vfgrasp bench sim", description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--objects", nargs="*", default=None, help="catalogue names (default: all)")
    p.add_argument("--resolutions", nargs="*", default=["424x240"],
                   help="424x240 640x480 848x480 (default 424x240)")
    p.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per episode")
    p.add_argument("--fps", type=int, default=30)
    args = p.parse_args(argv)
    results = []
    for res in args.resolutions:
        for name in args.objects or object_names():
            r = episode(name, res, args.seconds, args.fps)
            target = SOFT_TARGET_X if r["soft"] else RIGID_TARGET_X
            r["target_x"] = target
            r["meets_target"] = r["realtime_x"] >= target if res == "424x240" else None
            results.append(r)
            if not args.json:
                flag = {True: "ok", False: "SLOW", None: ""}[r["meets_target"]]
                print(f"{res:>8} {name:<16} {'soft' if r['soft'] else 'rigid':<5} "
                      f"{r['wall_per_sim_s']:.3f} s wall per sim s  ({r['realtime_x']:.1f}x real time, "
                      f"target {target:g}x) {flag}")
    if args.json:
        print(json.dumps({"benchmark": "sim", "results": results}, indent=2))
    return 0 if all(r["meets_target"] is not False for r in results) else 2
