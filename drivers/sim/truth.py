"""Ground truth of the simulated cell: what happened to the item, for tests and benchmarks only.

Per physics step: peak pad force per finger. Per frame: contacts (which fingers, the table),
item pose, compressive strain of its flex edges, the lift / drop / place state machine:

- held: both fingers touch the item;
- lifted: the item was held off the table (no table contact, centre 10 mm above its rest height);
- dropped: after a lift it left the hand before it was set down: no finger touches it, it is
  not supported by the table (no table contact and its centre more than SUPPORT_MM above its rest
  height; or the fingers last touched it more than LIFT_MM above its rest height: a long item
  falling out tilted touches the table with one end while its centre is still high), and either
  it has fallen more than DROP_FALL_MM relative to the hand since it was last held or it stayed
  out of the fingers for DROP_FRAMES frames in a row. One frame instant without a finger contact
  (contacts flicker on a held item: a pad and a face chatter at the sampled step) is not a drop;
  an item falling out of the hand is within a frame or two (free fall covers 5 mm in one 1/30 s
  frame, 22 mm in two);
- placed: after a lift, not dropped, it rests on the table again and the fingers let go of it
  there (not in the air);
- slip_mm: the largest displacement of the item relative to the hand since the grasp formed;
- damaged: pad force or strain over the item's limits, or a permanent (plastic) set.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from drivers.cell import TruthSource
from vfgrasp_bt.core.types import FINGERS

if TYPE_CHECKING:
    from drivers.sim.world import SimWorld

LIFT_MM = 10.0
# A fall of the item relative to the hand (after the last frame it was held) that means it left
# the hand: half the lift clearance, far more than the sub-millimetre wobble of a held item and
# what free fall covers in one frame at 30 fps (5.4 mm).
DROP_FALL_MM = 5.0
# Frames in a row out of both fingers (and off the table) that count as a drop even without a
# measured fall (e.g. it slid off sideways): 0.1 s at 30 fps.
DROP_FRAMES = 3
# An item whose centre is this close to its rest height is standing on the table (a table contact
# may flicker at the sampled instant like a finger contact): letting go of it there is a place.
SUPPORT_MM = 3.0
PLASTIC_EPS = 1e-4


class TruthTracker:
    def __init__(self, world: SimWorld):
        self.w = world
        self._f6 = np.zeros(6)
        self.reset()

    def reset(self) -> None:
        self.peak_force_n = {f: 0.0 for f in FINGERS}
        self.max_strain = 0.0
        self.held = False
        self.touching = {f: False for f in FINGERS}
        self.on_table = False
        self.lifted = False
        self.dropped = False
        self.placed = False
        self.slip_mm = 0.0
        self._grip_offset: np.ndarray | None = None
        self._held_offset: np.ndarray | None = None  # item centre - TCP at the last held frame
        self.free_frames = 0  # frames in a row without any finger contact
        self.fall_mm = 0.0  # fall relative to the hand since it was last held
        self.touch_height_mm: float | None = None  # item centre above rest at the last frame a finger touched it
        self.rest_z_mm = 0.0
        self.max_height_mm = 0.0
        self.plastic = False
        self.item_frames = 0
        self._rest_lengths: np.ndarray | None = None
        self.warnings_at_reset = self._warning_counts()

    def new_item(self) -> None:
        self.reset()
        # the item appears undeformed: its edge lengths now are the rest lengths
        self._rest_lengths = self._edge_lengths() if self.w.flex_id >= 0 else None
        self.rest_z_mm = float(self._centre_m()[2] * 1000.0)

    def removed(self) -> None:
        self.held = False
        self.touching = {f: False for f in FINGERS}

    def _warning_counts(self) -> dict[str, int]:
        mj = self.w.mj
        out = {}
        for name, value in mj.mjtWarning.__members__.items():
            if name == "mjNWARNING":
                continue
            out[name] = int(self.w.data.warning[int(value)].number)
        return out

    def item_force_n(self) -> dict[str, float]:
        """Normal force each finger applies to the item (contacts with other things excluded)."""
        w, d = self.w, self.w.data
        out = {f: 0.0 for f in FINGERS}
        n = int(d.ncon)
        if n == 0:
            return out
        geoms = d.contact.geom[:n]
        flexes = d.contact.flex[:n]
        for k in range(n):
            g0, g1 = int(geoms[k, 0]), int(geoms[k, 1])
            obj0 = g0 in w.object_geoms or (w.flex_id >= 0 and int(flexes[k, 0]) == w.flex_id)
            obj1 = g1 in w.object_geoms or (w.flex_id >= 0 and int(flexes[k, 1]) == w.flex_id)
            if obj0 == obj1:
                continue
            other = g1 if obj0 else g0
            for f in FINGERS:
                if other in w.finger_geoms[f]:
                    w.mj.mj_contactForce(w.model, d, k, self._f6)
                    out[f] += float(self._f6[0])
        return out

    def substep(self) -> None:
        if not self.w.object_present:
            return
        for f, force in self.item_force_n().items():
            if force > self.peak_force_n[f]:
                self.peak_force_n[f] = force

    def _centre_m(self) -> np.ndarray:
        return self.w.object_vertices_m().mean(axis=0)

    def _contacts(self) -> tuple[dict[str, bool], bool]:
        w, d = self.w, self.w.data
        touching = {f: False for f in FINGERS}
        table = False
        n = int(d.ncon)
        if n == 0:
            return touching, table
        geoms = np.array(d.contact.geom[:n])
        flexes = np.array(d.contact.flex[:n])
        for k in range(n):
            sides = []
            for s in (0, 1):
                g, fl = int(geoms[k, s]), int(flexes[k, s])
                sides.append("object" if (fl >= 0 and fl == w.flex_id) or g in w.object_geoms else g)
            if "object" not in sides or sides == ["object", "object"]:
                continue
            other = sides[1] if sides[0] == "object" else sides[0]
            if other == w.table_geom:
                table = True
            for f in FINGERS:
                if other in w.finger_geoms[f]:
                    touching[f] = True
        return touching, table

    def _edge_lengths(self) -> np.ndarray:
        w = self.w
        verts = w.object_vertices_m()
        a, n = w.edge_adr, w.edge_num
        edges = np.asarray(w.model.flex_edge[a:a + n])
        return np.linalg.norm(verts[edges[:, 0]] - verts[edges[:, 1]], axis=1)

    def _strain(self) -> float:
        """Largest compressive edge strain (rest - length) / rest; 0 for rigid items."""
        if self.w.flex_id < 0 or self._rest_lengths is None:
            return 0.0
        length = self._edge_lengths()
        rest = self._rest_lengths
        return float(max(0.0, np.max((rest - length) / np.maximum(rest, 1e-9))))

    def frame(self) -> None:
        w = self.w
        if not w.object_present:
            return
        self.item_frames += 1
        touching, table = self._contacts()
        held = all(touching.values())
        centre_mm = self._centre_m() * 1000.0
        self.max_height_mm = max(self.max_height_mm, float(centre_mm[2] - self.rest_z_mm))
        # the first frames let the item settle on the table
        if self.item_frames <= 3:
            self.rest_z_mm = min(self.rest_z_mm, float(centre_mm[2]))
        strain = self._strain()
        self.max_strain = max(self.max_strain, strain)
        if w.flex_id >= 0 and w.model.flex_plasticadr.size and np.any(
                np.abs(w.data.plastic) > PLASTIC_EPS):
            self.plastic = True
        off_table = not table and centre_mm[2] - self.rest_z_mm > LIFT_MM
        if held and off_table:
            self.lifted = True
        tcp = w.arm.pose[:3]
        offset = centre_mm - tcp
        if held:
            if self._grip_offset is None:
                self._grip_offset = offset
            self.slip_mm = max(self.slip_mm, float(np.linalg.norm(offset - self._grip_offset)))
            self._held_offset = offset
        touched = any(touching.values())
        height_mm = float(centre_mm[2] - self.rest_z_mm)
        if touched:
            self.touch_height_mm = height_mm
        # let go in the air: the fingers lost it while it was still lifted clear of the table. A
        # table contact then is a tilted end touching the table as it falls, not support
        left_high = not touched and self.touch_height_mm is not None and self.touch_height_mm > LIFT_MM
        self.free_frames = 0 if touched else self.free_frames + 1
        self.fall_mm = (float(self._held_offset[2] - offset[2])
                        if not touched and self._held_offset is not None else 0.0)
        supported = (table or height_mm <= SUPPORT_MM) and not left_high
        if (self.lifted and not self.dropped and not touched and not supported
                and (self.fall_mm > DROP_FALL_MM or self.free_frames >= DROP_FRAMES)):
            self.dropped = True
        if self.lifted and not self.dropped and supported and not touched:
            self.placed = True
        if self.free_frames >= DROP_FRAMES or (not touched and supported):
            # the grasp is over (let go, or lost): the next one measures its slip afresh
            self._grip_offset = None
            self._held_offset = None
            if supported:
                self.touch_height_mm = None
        self.held, self.touching, self.on_table = held, touching, table

    def damage(self) -> list[str]:
        spec = self.w.spec
        if spec is None:
            return []
        why = []
        for f in FINGERS:
            if self.peak_force_n[f] > spec.damage.max_pad_force_n:
                why.append(f"{f} pad force {self.peak_force_n[f]:.2f} N over the limit "
                           f"{spec.damage.max_pad_force_n:g} N")
        if spec.damage.max_strain is not None and self.max_strain > spec.damage.max_strain:
            why.append(f"compressive strain {self.max_strain:.3f} over the limit {spec.damage.max_strain:g}")
        if self.plastic:
            why.append(f"permanent set (strain passed the yield strain {spec.yield_strain:g})")
        return why

    def pose(self) -> dict[str, float]:
        w = self.w
        c = self._centre_m() * 1000.0
        if w.spec is None:
            return {}
        if w.spec.soft:
            nodes = np.array([w.data.xpos[b] for b in w.node_bodies])
            ref = w.node_ref
            plus = nodes[ref[:, 0] > ref[:, 0].mean()].mean(axis=0)
            minus = nodes[ref[:, 0] <= ref[:, 0].mean()].mean(axis=0)
            axis = plus - minus
            yaw = math.degrees(math.atan2(axis[1], axis[0]))
        else:
            q = w.data.xquat[w.object_body]
            yaw = math.degrees(math.atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] ** 2 + q[3] ** 2)))
        return {"x_mm": float(c[0]), "y_mm": float(c[1]), "z_mm": float(c[2]), "yaw_deg": float(yaw)}

    def snapshot(self) -> dict[str, Any]:
        w = self.w
        now = self._warning_counts()
        warnings = {k.removeprefix("mjWARN_").lower(): now[k] - self.warnings_at_reset.get(k, 0)
                    for k in now if now[k] - self.warnings_at_reset.get(k, 0) > 0}
        why = self.damage()
        spec = w.spec
        out: dict[str, Any] = {
            "time_s": round(w.time_s, 6),
            "object": spec.name if spec else None,
            "object_present": w.object_present,
            "soft": bool(spec and spec.soft),
            "instability_warnings": warnings,
            "arm_pose": [float(v) for v in w.arm.pose],
        }
        if not w.object_present:
            return out
        tcp = w.arm.pose[:3]
        pose = self.pose()
        out.update({
            "object_pose": pose,
            "placement": dict(w.placement),
            "height_mm": round(pose["z_mm"] - self.rest_z_mm, 3),
            "max_height_mm": round(self.max_height_mm, 3),
            "distance_to_tcp_mm": round(float(np.linalg.norm(np.array(
                [pose["x_mm"], pose["y_mm"], pose["z_mm"]]) - tcp)), 3),
            "held": self.held,
            "touching": dict(self.touching),
            "on_table": self.on_table,
            "lifted": self.lifted,
            "dropped": self.dropped,
            "placed": self.placed,
            "slip_mm": round(self.slip_mm, 3),
            "pad_force_n": {f: round(v, 4) for f, v in self.item_force_n().items()},
            "peak_pad_force_n": {f: round(v, 4) for f, v in self.peak_force_n.items()},
            "strain": round(self._strain(), 5),
            "max_strain": round(self.max_strain, 5),
            "permanent_set": self.plastic,
            "damaged": bool(why),
            "damage": why,
        })
        return out


class SimTruth(TruthSource):
    """The cell's TruthSource: a JSON-able snapshot of the tracker (behaviours never see it), with
    what domain randomisation drew for this item when it is on (`randomised`)."""

    def __init__(self, world: SimWorld, randomised: dict[str, Any] | None = None):
        self.world = world
        self.randomised = randomised

    def ground_truth(self) -> dict[str, Any]:
        out = self.world.truth.snapshot()
        if self.randomised is not None:
            out["randomised"] = self.randomised
        return out
