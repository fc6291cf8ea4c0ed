"""Both emulators in a process of their own, so that a measurement of the driver side does not share its
interpreter with them: the two-servo Dynamixel bus on a pseudo-terminal and the MG400 on loopback TCP
(`vfgrasp bench cycle` runs the hardware cell against them)."""

from __future__ import annotations

import multiprocessing
from dataclasses import dataclass
from typing import Any

from drivers.testing.settings import OPEN_COUNTS


def serve_emulators(conn: Any, home: tuple[float, float, float, float], open_counts: int) -> None:
    """The emulator process: the two-servo bus (one servo step per sync read) and the MG400 at `home`;
    sends their addresses, then answers 'reset' (fingers open, torque off) until 'stop'."""
    from drivers.testing.dynamixel_emulator import DynamixelEmulator, Servo
    from drivers.testing.mg400_emulator import MG400Emulator

    with DynamixelEmulator([Servo(1), Servo(2)], auto_step=True) as bus, MG400Emulator(home=home) as robot:
        conn.send({"port": bus.port, "ports": robot.ports})
        while (command := conn.recv()) != "stop":
            if command == "reset":
                with bus.lock:
                    for servo in bus.servos.values():
                        servo.reset_ram(present_position=open_counts)
            conn.send("ok")


@dataclass(frozen=True)
class Addresses:
    """Where the emulators listen (what `lab_config_text` reads from them)."""

    port: str
    ports: dict[str, int]


class Emulators:
    """The emulator process (fingers resetting to `open_counts`), started and stopped with `with`."""

    def __init__(self, home: tuple[float, float, float, float], open_counts: int = OPEN_COUNTS):
        ctx = multiprocessing.get_context("spawn")
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=serve_emulators, args=(child, home, open_counts), name="emulators",
                                   daemon=True)

    def __enter__(self) -> Emulators:
        self.process.start()
        try:
            got = self.conn.recv()
        except EOFError:
            raise RuntimeError(f"the emulator process ended before it was ready (exit {self.process.exitcode})") \
                from None
        self.addresses = Addresses(got["port"], got["ports"])
        return self

    def reset(self) -> None:
        self.conn.send("reset")
        self.conn.recv()

    def __exit__(self, *exc: object) -> None:
        try:
            self.conn.send("stop")
        except OSError:
            pass
        self.process.join(timeout=10)
        if self.process.is_alive():
            self.process.kill()
