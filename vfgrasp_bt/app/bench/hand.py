"""`vfgrasp bench hand`: the cost of one hand cycle (one sync write of both goal positions + one
sync read of position, current, moving, error and temperature of both servos) through
dynamixel-sdk and our driver, over the pseudo-terminal servo emulator (drivers/dynamixel_emulator).

A pty ignores the baud rate, so this measures software cost (SDK, driver, emulator, kernel), not
bus time: at 1 Mbps add ~0.6 ms of wire time for the same bytes, more with a Return Delay Time.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

from drivers.dynamixel_hand import DynamixelHand, DynamixelHandSettings, FingerCalibration
from drivers.testing.dynamixel_emulator import DynamixelEmulator, Servo


def measure(cycles: int) -> dict[str, float | int]:
    with DynamixelEmulator([Servo(1), Servo(2)], auto_step=True) as emu:
        settings = DynamixelHandSettings(port=emu.port, fingers={"left": FingerCalibration(1),
                                                                 "right": FingerCalibration(2)})
        hand = DynamixelHand(settings)
        hand.connect()
        try:
            for _ in range(20):  # warm-up
                hand.flush()
                hand.state()
            times_ms = []
            for i in range(cycles):
                c = 0.2 + 0.6 * (i % 50) / 50
                hand.command({"left": c, "right": c})
                t0 = time.perf_counter()
                hand.flush()
                hand.state()
                times_ms.append((time.perf_counter() - t0) * 1000.0)
        finally:
            hand.close()
        times_ms.sort()
        return {"cycles": cycles, "median_ms": statistics.median(times_ms),
                "p95_ms": times_ms[int(0.95 * (len(times_ms) - 1))],
                "p99_ms": times_ms[int(0.99 * (len(times_ms) - 1))], "max_ms": times_ms[-1],
                "retries": hand.retry_count, "sync_reads": emu.sync_reads, "sync_writes": emu.sync_writes}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="vfgrasp bench hand", description=__doc__.splitlines()[0])
    p.add_argument("--cycles", type=int, default=2000, help="measured cycles (default 2000)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    args = p.parse_args(argv)
    if args.cycles < 1:
        p.error("--cycles must be at least 1")
    r = measure(args.cycles)
    if args.json:
        print(json.dumps(r))
    else:
        print(f"hand cycle (sync write + sync read, 2 servos, pty emulator), {r['cycles']} cycles: "
              f"median {r['median_ms']:.3f} ms, p95 {r['p95_ms']:.3f} ms, p99 {r['p99_ms']:.3f} ms, "
              f"max {r['max_ms']:.3f} ms, {r['retries']} retried transactions", file=sys.stdout)
    return 0
