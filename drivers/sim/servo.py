"""The simulated finger servo: motor current <-> tendon force, and its speed.

Model (XM430-W350-like, docs/hardware.md §2, docs/simulation.md §4): stall torque 4.1 N m at 2.3 A
gives a torque constant of ~1.78 N m/A; part of the current only overcomes friction (no-load
~40 mA); the tendon winds on a 12 mm spool and loses part of the torque to gearbox and
tendon-sheath friction (efficiency 0.35).

    tendon_force_n = max(0, current_ma - 40) / 1000 * 1.78 * 0.35 / 0.012
    current_ma     = 40 + tendon_force_n * 0.012 / (1.78 * 0.35) * 1000

So the current limit caps the tendon force: 150 mA -> 5.7 N, 350 mA -> 16 N, 1000 mA -> 50 N
(the model caps the tendon at 60 N). A free finger draws only what its return springs need; a
blocked finger draws the limit, like Current-based Position mode on the real servo.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ServoModel:
    torque_constant_nm_a: float = 4.1 / 2.3
    efficiency: float = 0.35
    spool_radius_m: float = 0.012
    no_load_ma: float = 40.0
    default_limit_ma: float = 500.0
    max_limit_ma: float = 3200.0          # XM430 Current Limit 1193 LSB x 2.69 mA
    max_closure_per_s: float = 1.25       # open to closed in 0.8 s (46 rpm no-load, geared spool)

    def tendon_force_n(self, current_ma: float) -> float:
        amps = max(0.0, current_ma - self.no_load_ma) / 1000.0
        return amps * self.torque_constant_nm_a * self.efficiency / self.spool_radius_m

    def current_ma(self, tendon_force_n: float) -> float:
        torque = abs(tendon_force_n) * self.spool_radius_m
        return self.no_load_ma + torque / (self.torque_constant_nm_a * self.efficiency) * 1000.0
