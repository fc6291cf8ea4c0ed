"""One simulated cell world: the MuJoCo model and data, the latest device commands, lockstep time.

`advance_frame()` is the only thing that moves time: it runs the physics for one camera frame
period, applying the latest arm setpoints (per physics step, from the planned motion) and the
hand's tendon targets (rate-limited like a servo's profile). The devices in this package are thin
views of one `SimWorld`; the ground truth tracker watches every step.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from drivers.sim.catalogue import ObjectSpec
from drivers.sim.model import (
    DEFAULT_FLEX_MIN_VERTICES,
    OBJECT_GROUP,
    PARK_Z_M,
    CameraMount,
    HandGeometry,
    SceneParams,
    build_mjcf,
)
from drivers.sim.motion import ArmLimits, Brake, Segment
from drivers.sim.randomise import SceneJitter
from drivers.sim.render import (
    LABEL_ARM,
    LABEL_BACKGROUND,
    LABEL_HAND,
    LABEL_OBJECT,
    LABEL_TABLE,
    CameraRenderer,
    _mujoco,
)
from drivers.sim.servo import ServoModel
from drivers.sim.truth import TruthTracker
from vfgrasp_bt.core.types import FINGERS, Intrinsics, Pose

RESOLUTIONS = ((424, 240), (640, 480), (848, 480))
HOME_POSE = Pose(300.0, 0.0, 150.0, 0.0)
MAX_PHYSICS_STEP_S = 0.002


def d405_intrinsics(width: int, height: int) -> Intrinsics:
    """D405-like intrinsics: one unit at 848x480 has fx = fy ~ 426.6, ppx ~ 434.6 (docs/hardware.md §4).

    Other profiles are scaled from the sensor's 1280x720 mode (x 1/3 for 424x240, x 2/3 and cropped
    for 640x480), so the principal point keeps its offset from the centre in sensor pixels.
    """
    if (width, height) not in RESOLUTIONS:
        raise ValueError(f"unsupported resolution {width}x{height}")
    scale = height / 480.0
    fx = 426.6 * scale
    ppx = (width - 1) / 2.0 + (434.6 - 423.5) * scale
    ppy = (height - 1) / 2.0 + 2.0 * scale
    return Intrinsics(width, height, fx, fx, ppx, ppy)


@dataclass
class ArmMove:
    """One queued or running move; the Motion handed to behaviours wraps it."""

    goal: np.ndarray
    speed_mm_s: float
    accel_mm_s2: float
    segment: Segment | None = None
    started_s: float | None = None
    finished: bool = False
    cancelled: bool = False
    error: str | None = None


@dataclass
class ArmState4:
    pose: np.ndarray = field(default_factory=lambda: np.array(HOME_POSE.as_tuple(), dtype=float))
    vel: np.ndarray = field(default_factory=lambda: np.zeros(4))
    brake: Brake | None = None
    brake_started_s: float = 0.0


class SimWorld:
    """The model, the data and everything that changes them."""

    def __init__(self, obj: ObjectSpec | None, width: int = 424, height: int = 240, fps: float = 30.0,
                 seed: int = 0, hand: HandGeometry | None = None, arm_limits: ArmLimits | None = None,
                 servo: ServoModel | None = None, placement_offset_mm: tuple[float, float] = (0.0, 0.0),
                 camera: CameraMount | None = None, flex_min_vertices: int = DEFAULT_FLEX_MIN_VERTICES,
                 contact_floor_mass_g: float = 0.0, jitter: SceneJitter | None = None):
        mj = _mujoco()
        self.mj = mj
        self.spec = obj
        self.fps = float(fps)
        self.seed = int(seed)
        self.placement_offset_mm = (float(placement_offset_mm[0]), float(placement_offset_mm[1]))
        self.intrinsics = d405_intrinsics(width, height)
        self.substeps = max(1, math.ceil((1.0 / self.fps) / MAX_PHYSICS_STEP_S - 1e-9))
        self.timestep_s = (1.0 / self.fps) / self.substeps
        self.hand_geometry = hand or HandGeometry()
        self.limits = arm_limits or ArmLimits()
        self.servo = servo or ServoModel()
        self.scene = SceneParams(self.intrinsics, self.timestep_s,
                                 self.hand_geometry, camera or CameraMount(), int(flex_min_vertices),
                                 float(contact_floor_mass_g))
        self.xml = build_mjcf(self.scene, obj)
        self.model = mj.MjModel.from_xml_string(self.xml)
        self.jitter = jitter
        if jitter is not None:
            jitter.apply_lights(self.model)
        self.data = mj.MjData(self.model)
        self._ids()
        self._renderer: CameraRenderer | None = None
        self.frame_index = 0
        self.feeds = 0
        self.object_present = False
        self.placement: dict[str, float] = {}
        # arm
        self.arm = ArmState4()
        self.queue: deque[ArmMove] = deque()
        # hand: tendon length targets (m, <= 0) and the servo's present setpoint
        self.tendon_target = {f: 0.0 for f in FINGERS}
        self.tendon_setpoint = {f: 0.0 for f in FINGERS}
        self.torque_on = True
        self.current_limit_ma = self.servo.default_limit_ma
        self.truth = TruthTracker(self)
        self.reset()

    def _ids(self) -> None:
        mj, m = self.mj, self.model
        name = mj.mj_name2id
        self.arm_qadr = [int(m.jnt_qposadr[name(m, mj.mjtObj.mjOBJ_JOINT, j)])
                         for j in ("arm_x", "arm_y", "arm_z", "arm_r")]
        self.arm_vadr = [int(m.jnt_dofadr[name(m, mj.mjtObj.mjOBJ_JOINT, j)])
                         for j in ("arm_x", "arm_y", "arm_z", "arm_r")]
        self.tendon_id = {f: name(m, mj.mjtObj.mjOBJ_TENDON, f"{f}_tendon") for f in FINGERS}
        self.actuator_id = {f: name(m, mj.mjtObj.mjOBJ_ACTUATOR, f"{f}_motor") for f in FINGERS}
        self.joint_qadr = {f: [int(m.jnt_qposadr[name(m, mj.mjtObj.mjOBJ_JOINT, f"{f}_j{k}")])
                               for k in (1, 2)] for f in FINGERS}
        self.touch_adr = {f: [int(m.sensor_adr[name(m, mj.mjtObj.mjOBJ_SENSOR, f"{f}_{link}_touch")])
                              for link in ("proximal", "distal")] for f in FINGERS}
        self.finger_geoms: dict[str, set[int]] = {f: set() for f in FINGERS}
        self.labels_of_geom = np.zeros(m.ngeom, dtype=np.uint8)
        self.object_geoms: set[int] = set()
        for g in range(m.ngeom):
            gname = mj.mj_id2name(m, mj.mjtObj.mjOBJ_GEOM, g) or ""
            finger = gname.split("_")[0]
            if finger in FINGERS:
                self.finger_geoms[finger].add(g)
                self.labels_of_geom[g] = LABEL_HAND
            elif gname == "table":
                self.labels_of_geom[g] = LABEL_TABLE
            elif gname.startswith("object"):
                self.object_geoms.add(g)
                self.labels_of_geom[g] = LABEL_OBJECT
            elif gname == "floor":
                self.labels_of_geom[g] = LABEL_BACKGROUND
            else:
                self.labels_of_geom[g] = LABEL_ARM
        self.table_geom = name(m, mj.mjtObj.mjOBJ_GEOM, "table")
        self.flex_id = -1
        self.node_bodies: list[int] = []
        self.node_qadr: list[int] = []
        self.object_body = -1
        if self.spec is not None and self.spec.soft:
            self.flex_id = name(m, mj.mjtObj.mjOBJ_FLEX, "object")
            adr, num = int(m.flex_nodeadr[self.flex_id]), int(m.flex_nodenum[self.flex_id])
            self.node_bodies = [int(b) for b in m.flex_nodebodyid[adr:adr + num]]
            self.node_qadr = [int(m.jnt_qposadr[m.body_jntadr[b]]) for b in self.node_bodies]
            self.node_vadr = [int(m.jnt_dofadr[m.body_jntadr[b]]) for b in self.node_bodies]
            self.node_ref = np.array([m.body_pos[b] for b in self.node_bodies])
            self.edge_adr = int(m.flex_edgeadr[self.flex_id])
            self.edge_num = int(m.flex_edgenum[self.flex_id])
        elif self.spec is not None:
            self.object_body = name(m, mj.mjtObj.mjOBJ_BODY, "object")
            jnt = int(m.body_jntadr[self.object_body])
            self.obj_qadr = int(m.jnt_qposadr[jnt])
            self.obj_vadr = int(m.jnt_dofadr[jnt])

    # -- time ------------------------------------------------------------------------------

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def reset(self) -> None:
        """Empty table, hand open at the home pose, time 0."""
        self.mj.mj_resetData(self.model, self.data)
        self.arm = ArmState4()
        self.queue.clear()
        self._write_arm()
        self.object_present = False
        self._park()
        self.mj.mj_forward(self.model, self.data)
        self.truth.reset()

    def advance_frame(self) -> None:
        """One camera frame period of physics with the latest commands."""
        for _ in range(self.substeps):
            self._apply_arm()
            self._apply_hand()
            if not self.object_present:
                self._park()
            self.mj.mj_step(self.model, self.data)
            self.truth.substep()
        self._apply_arm(write_only=True)
        self.mj.mj_forward(self.model, self.data)
        self.frame_index += 1
        self.truth.frame()

    # -- arm -------------------------------------------------------------------------------

    def _write_arm(self) -> None:
        q, v = self.data.qpos, self.data.qvel
        p, dp = self.arm.pose, self.arm.vel
        for k in range(3):
            q[self.arm_qadr[k]] = p[k] / 1000.0
            v[self.arm_vadr[k]] = dp[k] / 1000.0
        q[self.arm_qadr[3]] = math.radians(p[3])
        v[self.arm_vadr[3]] = math.radians(dp[3])

    def _apply_arm(self, write_only: bool = False) -> None:
        """The arm is position controlled and not back-drivable (an industrial arm): its joints
        follow the planned profile exactly, whatever the contacts."""
        if not write_only:
            t = self.time_s
            a = self.arm
            if a.brake is not None:
                a.pose, a.vel = a.brake.at(t - a.brake_started_s)
                if t - a.brake_started_s >= a.brake.duration_s:
                    a.pose, a.vel, a.brake = a.brake.at(a.brake.duration_s)[0], np.zeros(4), None
            else:
                while self.queue:
                    move = self.queue[0]
                    if move.segment is None:
                        move.segment = Segment.plan(a.pose.copy(), move.goal, move.speed_mm_s,
                                                    move.accel_mm_s2, self.limits)
                        move.started_s = t
                    local = t - (move.started_s if move.started_s is not None else t)
                    a.pose, a.vel = move.segment.at(local)
                    if local >= move.segment.duration_s:
                        a.pose, a.vel = move.goal.copy(), np.zeros(4)
                        move.finished = True
                        self.queue.popleft()
                        continue
                    break
        self._write_arm()

    def queue_move(self, move: ArmMove) -> None:
        self.queue.append(move)

    def brake(self, reason: str) -> None:
        """Stop now at the maximum deceleration; every queued move ends with `reason`."""
        for move in self.queue:
            move.cancelled = True
            move.error = reason
        self.queue.clear()
        if np.any(self.arm.vel != 0.0):
            self.arm.brake = Brake(self.arm.pose.copy(), self.arm.vel.copy(),
                                   self.limits.max_accel_mm_s2, self.limits.max_r_accel_deg_s2)
            self.arm.brake_started_s = self.time_s

    @property
    def arm_moving(self) -> bool:
        return bool(self.queue) or self.arm.brake is not None

    # -- hand ------------------------------------------------------------------------------

    def _apply_hand(self) -> None:
        m, d = self.model, self.data
        h = self.hand_geometry
        rate = self.servo.max_closure_per_s * abs(h.closed_length_m) * self.timestep_s
        limit = self.servo.tendon_force_n(self.current_limit_ma) if self.torque_on else 0.0
        limit = min(limit, h.max_tendon_force_n)
        for f in FINGERS:
            sp, tgt = self.tendon_setpoint[f], self.tendon_target[f]
            sp += float(np.clip(tgt - sp, -rate, rate))
            self.tendon_setpoint[f] = sp
            a = self.actuator_id[f]
            d.ctrl[a] = sp
            m.actuator_forcerange[a] = (-limit, 0.0)

    def closure_of_length(self, length_m: float) -> float:
        return float(np.clip(length_m / self.hand_geometry.closed_length_m, 0.0, 1.0))

    def length_of_closure(self, closure: float) -> float:
        return float(np.clip(closure, 0.0, 1.0)) * self.hand_geometry.closed_length_m

    def finger_closure(self, finger: str) -> float:
        return self.closure_of_length(float(self.data.ten_length[self.tendon_id[finger]]))

    def finger_tendon_force_n(self, finger: str) -> float:
        return abs(float(self.data.actuator_force[self.actuator_id[finger]]))

    def finger_speed_per_s(self, finger: str) -> float:
        v = float(self.data.ten_velocity[self.tendon_id[finger]])
        return abs(v / self.hand_geometry.closed_length_m)

    def pad_force_n(self, finger: str) -> float:
        return float(sum(self.data.sensordata[a] for a in self.touch_adr[finger]))

    # -- the item --------------------------------------------------------------------------

    def _set_object_pose(self, x_m: float, y_m: float, z_m: float, yaw_rad: float) -> None:
        d = self.data
        if self.spec is None:
            return
        if self.spec.soft:
            c, s = math.cos(yaw_rad), math.sin(yaw_rad)
            rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            for ref, qa, va in zip(self.node_ref, self.node_qadr, self.node_vadr, strict=True):
                want = rot @ ref + np.array([x_m, y_m, z_m])
                d.qpos[qa:qa + 3] = want - ref
                d.qvel[va:va + 3] = 0.0
        else:
            half = self.spec.height_mm / 2000.0
            d.qpos[self.obj_qadr:self.obj_qadr + 3] = (x_m, y_m, z_m + half)
            d.qpos[self.obj_qadr + 3:self.obj_qadr + 7] = (math.cos(yaw_rad / 2), 0.0, 0.0,
                                                           math.sin(yaw_rad / 2))
            d.qvel[self.obj_vadr:self.obj_vadr + 6] = 0.0

    def _park(self) -> None:
        self._set_object_pose(0.0, 0.0, PARK_Z_M, 0.0)

    def place_object(self) -> dict[str, float]:
        """Put a fresh item on the table below the hand, between the open fingers, offset within
        the item's randomisation ranges (deterministic in seed and feed count) plus the cell's fixed
        `placement_offset_mm` (hand frame: x along the closing axis, y across the fingers)."""
        if self.spec is None:
            raise RuntimeError("this world has no object")
        self.feeds += 1
        rng = np.random.default_rng([self.seed, self.feeds])
        p = self.spec.placement
        dx = float(rng.uniform(*p.x_mm)) if p.x_mm[1] > p.x_mm[0] else p.x_mm[0]
        dy = float(rng.uniform(*p.y_mm)) if p.y_mm[1] > p.y_mm[0] else p.y_mm[0]
        dyaw = float(rng.uniform(*p.yaw_deg)) if p.yaw_deg[1] > p.yaw_deg[0] else p.yaw_deg[0]
        dx += self.placement_offset_mm[0]
        dy += self.placement_offset_mm[1]
        x, y, _, r = self.arm.pose
        cr, sr = math.cos(math.radians(r)), math.sin(math.radians(r))
        cx = x + cr * dx - sr * dy
        cy = y + sr * dx + cr * dy
        yaw = r + dyaw
        if self.spec.soft and self.model.flex_plasticadr.size:
            self.data.plastic[:] = 0.0
        self._set_object_pose(cx / 1000.0, cy / 1000.0, 0.0005, math.radians(yaw))
        self.object_present = True
        self.placement = {"dx_mm": dx, "dy_mm": dy, "dyaw_deg": dyaw, "x_mm": cx, "y_mm": cy,
                          "yaw_deg": yaw}
        self.mj.mj_forward(self.model, self.data)
        self.truth.new_item()
        return dict(self.placement)

    def remove_object(self) -> None:
        self.object_present = False
        self._park()
        if self.spec is not None and self.spec.soft and self.model.flex_plasticadr.size:
            self.data.plastic[:] = 0.0
        self.mj.mj_forward(self.model, self.data)
        self.truth.removed()

    def object_vertices_m(self) -> np.ndarray:
        """World positions (N, 3) describing the item: flex vertices, or its body origin."""
        d = self.data
        if self.spec is None:
            return np.zeros((0, 3))
        if self.spec.soft:
            adr = int(self.model.flex_vertadr[self.flex_id])
            num = int(self.model.flex_vertnum[self.flex_id])
            return np.array(d.flexvert_xpos[adr:adr + num])
        return np.array(d.xpos[self.object_body])[None, :]

    # -- rendering -------------------------------------------------------------------------

    @property
    def renderer(self) -> CameraRenderer:
        if self._renderer is None:
            self._renderer = CameraRenderer(self.model, "d405", self.intrinsics.width,
                                            self.intrinsics.height)
        return self._renderer

    def render(self) -> tuple[np.ndarray, np.ndarray]:
        bgr, depth = self.renderer.render(self.data)
        if self.jitter is not None:
            bgr = self.jitter.noisy(bgr, self.frame_index)
        return bgr, depth

    def segment(self) -> np.ndarray:
        return self.renderer.segment(self.data, self.labels_of_geom)

    def camera_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Camera position (m) and rotation (3x3, columns = OpenCV x right, y down, z forward)."""
        cid = self.mj.mj_name2id(self.model, self.mj.mjtObj.mjOBJ_CAMERA, "d405")
        pos = np.array(self.data.cam_xpos[cid])
        rot = np.array(self.data.cam_xmat[cid]).reshape(3, 3)
        return pos, rot @ np.diag([1.0, -1.0, -1.0])

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


__all__ = ["HOME_POSE", "OBJECT_GROUP", "RESOLUTIONS", "ArmMove", "SimWorld", "d405_intrinsics"]
