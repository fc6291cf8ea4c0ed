"""MJCF for the simulated cell, built from parameters: table, four-axis arm stand-in, T-42-like hand,
eye-in-hand D405-like camera, lights and one catalogue object (parked out of sight until fed).

Frames: the world is the arm's base frame, metres; the table surface is z = 0. The arm's four
joints (x, y, z slides, r hinge) carry the hand frame whose origin is the tool centre point (TCP),
midway between the fingertip pads with the fingers open, so the joint values are the arm Pose.
In the hand frame the fingers close along x (`left` finger at -x), hang down from the palm at
+z, and the camera sits in front (-y) looking at the TCP with its image x along hand x, so the
left finger is on the image's left.

Facts behind the numbers: docs/simulation.md §3-§7 (camera, finger ratios, solver options, flex
settings, contact) and docs/hardware.md §1, §4 (T-42, D405).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from drivers.sim.catalogue import ObjectSpec, dot_color
from vfgrasp_bt.core.types import FINGERS, HAND_APPEARANCE, Intrinsics

PARK_Z_M = -2.0
"""Where the item waits before it is fed: under the (visual-only) floor, out of every view."""

OBJECT_GROUP = 2


@dataclass(frozen=True)
class HandGeometry:
    """T-42-like two-link fingers (metres, radians, N m/rad). Wrapping needs r1/k1 >> r2/k2."""

    open_gap_m: float = 0.110
    proximal_m: float = 0.060
    distal_m: float = 0.045
    tip_to_pad_centre_m: float = 0.015
    link_thickness_m: float = 0.012
    link_width_m: float = 0.022
    pad_thickness_m: float = 0.003
    r1_m: float = 0.018
    r2_m: float = 0.005
    k1_nm_rad: float = 0.03
    k2_nm_rad: float = 0.10
    preload_rad: float = 0.25
    q1_max_rad: float = 1.6
    q2_max_rad: float = 1.6
    q2_out_rad: float = 0.6    # the distal link may tilt outward to lie flat on an object
    # ... but the distal pads always converge towards the tips by at least this angle: a stop
    # (a limited fixed tendon) keeps q1 + q2 >= min_pad_convergence_rad. Without it a pad pressed
    # near its tip tilts out (the pad force's lever beats the tendon's r2 = 5 mm), the two pads
    # form a wedge widening downward, and a low slippery item (a fatty patty, mu 0.2 < tan of the
    # wedge angle) is squeezed out downward whatever the force. Pads converging slightly carry
    # the item from below instead. None: no stop (the free 0.6 rad outward tilt).
    min_pad_convergence_rad: float | None = 0.05
    tendon_kp_n_m: float = 4000.0
    max_tendon_force_n: float = 60.0
    palm_half_m: tuple[float, float, float] = (0.085, 0.030, 0.015)

    @property
    def hinge_z_m(self) -> float:
        return self.proximal_m + self.distal_m - self.tip_to_pad_centre_m

    @property
    def link_x_m(self) -> float:
        return self.open_gap_m / 2 + self.pad_thickness_m + self.link_thickness_m / 2

    @property
    def closed_length_m(self) -> float:
        """Tendon length at full closure (the open length is 0; pulling makes it negative)."""
        return -(self.r1_m * self.q1_max_rad + self.r2_m * self.q2_max_rad)


@dataclass(frozen=True)
class CameraMount:
    """Eye-in-hand camera position in the hand frame, aimed at the TCP."""

    pos_m: tuple[float, float, float] = (0.0, -0.095, 0.075)
    target_m: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def xyaxes(self) -> tuple[float, ...]:
        vx, vy, vz = (t - p for t, p in zip(self.target_m, self.pos_m, strict=True))
        n = math.sqrt(vx * vx + vy * vy + vz * vz)
        zc = (-vx / n, -vy / n, -vz / n)          # MuJoCo cameras look along their -z
        xc = (1.0, 0.0, 0.0)
        yc = (zc[1] * xc[2] - zc[2] * xc[1], zc[2] * xc[0] - zc[0] * xc[2], zc[0] * xc[1] - zc[1] * xc[0])
        return (*xc, *yc)


DEFAULT_FLEX_MIN_VERTICES = 4
"""Fewest collision vertices per axis of a soft item; the product recipes are tuned on 4. Through 4x4
vertices a small item (a 30 mm strawberry) touches a pad differently with its yaw, so a cell that
measures stiffness uses more (sim_848: 6; docs/simulation.md §7)."""
FLEX_MIN_VERTICES_RANGE = (4, 8)


@dataclass(frozen=True)
class SceneParams:
    intrinsics: Intrinsics
    timestep_s: float
    hand: HandGeometry = HandGeometry()
    camera: CameraMount = CameraMount()
    flex_min_vertices: int = DEFAULT_FLEX_MIN_VERTICES
    contact_floor_mass_g: float = 0.0


def _f(*values: float) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _rgba(color_bgr: tuple[int, int, int], alpha: float = 1.0) -> str:
    b, g, r = color_bgr
    return _f(r / 255, g / 255, b / 255, alpha)


def _rgb(color_bgr: tuple[int, int, int]) -> str:
    b, g, r = color_bgr
    return _f(r / 255, g / 255, b / 255)


HAND_RGBA = _rgba(HAND_APPEARANCE.color_bgr)
GREY_RGBA = "0.55 0.55 0.57 1"


def _finger(name: str, sign: int, h: HandGeometry) -> str:
    """One finger; sign -1 = left (at -x, closes towards +x), +1 = right."""
    axis = f"0 {sign} 0"    # positive angle = closing for both fingers
    joint = 'damping="0.004" armature="0.0001" limited="true"'
    proximal = _link(name, "proximal", h.proximal_m, h.proximal_m / 2 - 0.006, 0.02, sign, h)
    distal = _link(name, "distal", h.distal_m, h.distal_m / 2 - 0.004, 0.015, sign, h)
    return f"""
        <body name="{name}_proximal" gravcomp="1" pos="{_f(sign * h.link_x_m, 0, h.hinge_z_m)}">
          <joint name="{name}_j1" type="hinge" axis="{axis}" range="0 {h.q1_max_rad}" {joint}
                 stiffness="{h.k1_nm_rad}" springref="{-h.preload_rad}"/>{proximal}
          <body name="{name}_distal" gravcomp="1" pos="{_f(0, 0, -h.proximal_m)}">
            <joint name="{name}_j2" type="hinge" axis="{axis}" range="{-h.q2_out_rad} {h.q2_max_rad}" {joint}
                   stiffness="{h.k2_nm_rad}" springref="0"/>{distal}
          </body>
        </body>"""


def _link(name: str, part: str, length_m: float, pad_half_m: float, mass_kg: float, sign: int,
          h: HandGeometry) -> str:
    """One phalanx of a finger: the link, its pad on the closing side, and the touch sensor's site
    that reads the force on the phalanx's closing half, pad and link over their whole length and
    width, 2 mm past the faces: an item pressed by the link's tip corner beyond the pad (a thin item
    below the pads) loads the finger as much as one on the pad, and a force limit blind to it would
    let the grip crush it. The back half (what the finger's outside meets) is not read."""
    t, w, pt = h.link_thickness_m / 2, h.link_width_m / 2, h.pad_thickness_m / 2
    pad_x, mid = -sign * (t + pt), -length_m / 2
    skin = 0.002
    return f"""
          <geom name="{name}_{part}_link" type="box" size="{_f(t, w, length_m / 2)}"
                pos="{_f(0, 0, mid)}" mass="{mass_kg:g}" rgba="{HAND_RGBA}" class="hand"/>
          <geom name="{name}_{part}_pad" type="box" size="{_f(pt, w * 0.9, pad_half_m)}"
                pos="{_f(pad_x, 0, mid)}" mass="0.002" rgba="{HAND_RGBA}" class="pad"/>
          <site name="{name}_{part}_touch" type="box" size="{_f(t / 2 + pt + skin / 2, w + skin, length_m / 2 + skin)}"
                pos="{_f(-sign * (t / 2 + pt + skin / 2), 0, mid)}" rgba="0 0 0 0"/>"""


def _object_assets(obj: ObjectSpec) -> str:
    out = []
    for i, col in enumerate(obj.appearance.colors_bgr):
        tex = obj.appearance.texture
        if tex is None:
            out.append(f'<material name="obj_mat{i}" rgba="{_rgba(col)}" specular="0.2"/>')
            continue
        # several colours on one soft body: the second colour becomes the dots
        mark = (obj.appearance.colors_bgr[1] if obj.soft and len(obj.appearance.colors_bgr) > 1
                else dot_color(col, tex.contrast))
        out.append(f'<texture name="obj_tex{i}" type="2d" builtin="flat" mark="random" '
                   f'random="{tex.dots:g}" width="{tex.texels}" height="{tex.texels}" '
                   f'rgb1="{_rgb(col)}" markrgb="{_rgb(mark)}"/>')
        out.append(f'<material name="obj_mat{i}" texture="obj_tex{i}" texuniform="false" '
                   f'texrepeat="1 1" specular="0.2"/>')
    return "\n    ".join(out)


def _axis_quat(axis: str) -> str:
    """Quaternion turning a shape's own z axis onto `axis`."""
    s = math.sqrt(0.5)
    return {"z": "1 0 0 0", "x": _f(s, 0, s, 0), "y": _f(s, -s, 0, 0)}[axis]


def _axis_size(obj: ObjectSpec) -> tuple[float, float, float]:
    """size_mm reordered into the shape's own frame (its axis along z), metres."""
    x, y, z = (v / 1000 for v in obj.size_mm)
    return {"z": (x, y, z), "x": (z, y, x), "y": (x, z, y)}[obj.axis]


# Contact softness (docs/simulation.md §7): MuJoCo's constraints act on accelerations, so with the
# items' solref and the default solimp (0.9 0.95) the contact's force stiffness scales with the item's
# mass. A light item sinks further into a pad under the same force: it reads softer than it is in a
# stiffness probe and creeps in a grip.
#
# Mass-scaled impedance (opt-in per cell: `contact_floor_mass_g`, 0 = MuJoCo's default contact, which
# the product recipes are tuned on): in a static contact the penetration is r = (1 - d) / d * F / (m k),
# so scaling the impedance ratio (1 - d) / d by s = m / floor gives an item lighter than the floor the
# static force stiffness of a floor-mass item while the acceleration-level transient stays stable at
# the 2 ms step; heavier items keep the default. The damping b ~ 1 / timeconst is divided by
# s^CONTACT_DAMPING_EXPONENT (timeconst / s^p, dampratio * s^p: the same k) so a finger's impact does
# not throw the light item; a larger exponent leaves a light item bouncing or oscillating at the 2 ms
# step. Effective mass: the body's for a rigid item; half the flex mass for a trilinear flex (a flex
# resting on its face sinks like a rigid body of half its mass).
CONTACT_TIMECONST_S = 0.004
CONTACT_SOLIMP = (0.9, 0.95, 0.001)    # MuJoCo's default (dmin, dmax, width)
CONTACT_DAMPING_EXPONENT = 0.25
FLEX_CONTACT_MASS_FRACTION = 0.5
CONTACT_FLOOR_RANGE_G = (0.0, 1000.0)


def contact_effective_mass_g(obj: ObjectSpec) -> float:
    """The mass the item's contacts see (g): the rigid body's mass, or FLEX_CONTACT_MASS_FRACTION of a flex's."""
    return obj.mass_g * (FLEX_CONTACT_MASS_FRACTION if obj.soft else 1.0)


def _mass_scale(effective_mass_g: float, floor_g: float) -> float:
    return 1.0 if floor_g <= 0 else min(max(effective_mass_g, 1e-3) / floor_g, 1.0)


def contact_solref(effective_mass_g: float, floor_g: float = 0.0,
                   damping_exponent: float = CONTACT_DAMPING_EXPONENT) -> str:
    """solref: the default timeconst / dampratio for items at or above the floor mass (or with no
    floor); lighter items keep the acceleration stiffness k with the damping b divided by s^p."""
    q = _mass_scale(effective_mass_g, floor_g) ** damping_exponent
    return f"{CONTACT_TIMECONST_S / q:.6g} {q:.6g}"


def contact_solimp(effective_mass_g: float, floor_g: float = 0.0) -> str:
    """solimp giving an item of this effective contact mass the static force stiffness of a
    `floor_g` item with the default impedance (never softer than the default)."""
    dmin, dmax, width = CONTACT_SOLIMP
    s = _mass_scale(effective_mass_g, floor_g)
    lo, hi = (1.0 / (1.0 + s * (1.0 - d) / d) for d in (dmin, dmax))
    return f"{lo:.6g} {hi:.6g} {width:g}"


def _contact_params(obj: ObjectSpec, floor_g: float) -> str:
    m = contact_effective_mass_g(obj)
    if _mass_scale(m, floor_g) >= 1.0:
        return f'solref="{CONTACT_TIMECONST_S:g} 1"'  # MuJoCo's default impedance
    return f'solref="{contact_solref(m, floor_g)}" solimp="{contact_solimp(m, floor_g)}"'


def _rigid_geoms(obj: ObjectSpec, contact_floor_g: float = 0.0) -> str:
    """Rigid item: one geom, or horizontal bands for several colours (box/cylinder/disc)."""
    sx, sy, sz = _axis_size(obj)
    colors = obj.appearance.colors_bgr
    contact = (f'condim="4" priority="1" friction="{obj.friction:g} 0.005 0.0001" '
               f'{_contact_params(obj, contact_floor_g)} group="{OBJECT_GROUP}"')
    quat = _axis_quat(obj.axis)
    bands = len(colors) if obj.shape in ("box", "cylinder", "disc") and obj.axis == "z" else 1
    geoms = []
    for i in range(bands):
        hz = sz / 2 / bands
        z0 = -sz / 2 + hz * (2 * i + 1)
        mass = obj.mass_g / 1000 / bands
        if obj.shape == "box":
            g = f'type="box" size="{_f(sx / 2, sy / 2, hz)}"'
        elif obj.shape in ("cylinder", "disc"):
            g = f'type="cylinder" size="{_f(max(sx, sy) / 2, hz)}"'
        elif obj.shape == "capsule":
            r = max(sx, sy) / 2
            g = f'type="capsule" size="{_f(r, max(sz / 2 - r, 0.0005))}"'
        else:   # ellipsoid, thin_shell (a rigid shell keeps its outer shape)
            g = f'type="ellipsoid" size="{_f(sx / 2, sy / 2, sz / 2)}"'
        geoms.append(f'<geom name="object_geom{i}" {g} pos="{_f(0, 0, z0)}" quat="{quat}" '
                     f'mass="{mass:.6g}" material="obj_mat{i % len(colors)}" {contact}/>')
    return "\n      ".join(geoms)


def flex_counts(obj: ObjectSpec, min_vertices: int = DEFAULT_FLEX_MIN_VERTICES) -> tuple[int, int, int]:
    """Modest vertex counts (collision resolution) per axis of the shape's own frame: one per ~12 mm,
    at least `min_vertices`, at most 8."""
    sx, sy, sz = _axis_size(obj)
    top = FLEX_MIN_VERTICES_RANGE[1]
    return tuple(max(min_vertices, min(top, round(s / 0.012) + 1)) for s in (sx, sy, sz))  # type: ignore[return-value]


def _soft_object(obj: ObjectSpec, min_vertices: int = DEFAULT_FLEX_MIN_VERTICES, contact_floor_g: float = 0.0) -> str:
    """Soft item: a trilinear flexcomp (24 dofs whatever the vertex count), reference pose at the
    world origin resting on the table; the world moves it through its node joints."""
    sx, sy, sz = _axis_size(obj)
    nx, ny, nz = flex_counts(obj, min_vertices)
    mass = obj.mass_g / 1000
    ftype = {"box": "box", "ellipsoid": "ellipsoid", "cylinder": "cylinder", "disc": "cylinder"}[obj.shape]
    quat = _axis_quat(obj.axis)
    radius = 0.001
    contact = (f'<contact condim="4" priority="1" friction="{obj.friction:g} 0.005 0.0001" '
               f'selfcollide="none" {_contact_params(obj, contact_floor_g)}/>')
    yield_attr = f' yield="{obj.yield_strain:g}"' if obj.yield_strain is not None else ""
    spacing = _f(sx / (nx - 1), sy / (ny - 1), sz / (nz - 1))
    return f"""
    <flexcomp name="object" type="{ftype}" dim="3" count="{nx} {ny} {nz}" spacing="{spacing}"
              pos="{_f(0, 0, sz / 2)}" quat="{quat}" radius="{radius}" mass="{mass:.6g}"
              material="obj_mat0" dof="trilinear" group="{OBJECT_GROUP}">
      {contact}
      <elasticity young="{obj.young_pa:.6g}" poisson="{obj.poisson:g}" damping="{obj.damping:g}"{yield_attr}/>
    </flexcomp>"""


def build_mjcf(scene: SceneParams, obj: ObjectSpec | None) -> str:
    """The whole cell as MJCF text. `obj` None gives an empty table (for tests and snapshots)."""
    h = scene.hand
    cam = scene.camera
    image = scene.intrinsics
    half_w, half_h = image.width / 2 - 0.5, image.height / 2 - 0.5
    # MuJoCo's principal offset is measured from the image centre, sign opposite to OpenCV's
    # (docs/simulation.md §3; checked by tests/drivers/sim/test_sim_render.py)
    principal = _f(half_w - image.ppx, half_h - image.ppy)
    offw, offh = max(image.width, 64), max(image.height, 64)
    fingers = "".join(_finger(n, s, h) for n, s in zip(FINGERS, (-1, 1), strict=True))
    tendons = "\n    ".join(
        f'<fixed name="{n}_tendon"><joint joint="{n}_j1" coef="{-h.r1_m}"/>'
        f'<joint joint="{n}_j2" coef="{-h.r2_m}"/></fixed>' for n in FINGERS)
    if h.min_pad_convergence_rad is not None:
        tendons += "".join(
            f'\n    <fixed name="{n}_pad_stop" limited="true" range="{h.min_pad_convergence_rad:g} 10">'
            f'<joint joint="{n}_j1" coef="1"/><joint joint="{n}_j2" coef="1"/></fixed>' for n in FINGERS)
    actuators = "\n    ".join(
        f'<position name="{n}_motor" tendon="{n}_tendon" kp="{h.tendon_kp_n_m:g}" dampratio="1" '
        f'ctrlrange="{h.closed_length_m:.6g} 0" forcelimited="true" '
        f'forcerange="{-h.max_tendon_force_n:g} 0"/>' for n in FINGERS)
    sensors = "\n    ".join(f'<touch name="{n}_{link}_touch" site="{n}_{link}_touch"/>'
                            for n in FINGERS for link in ("proximal", "distal"))
    obj_assets = _object_assets(obj) if obj is not None else ""
    if obj is None:
        obj_body = ""
    elif obj.soft:
        obj_body = _soft_object(obj, scene.flex_min_vertices, scene.contact_floor_mass_g)
    else:
        obj_body = f"""
    <body name="object" pos="0 0 {PARK_Z_M}">
      <freejoint name="object_free"/>
      {_rigid_geoms(obj, scene.contact_floor_mass_g)}
    </body>"""
    px, py, pz = h.palm_half_m
    return f"""<mujoco model="vfgrasp_sim_cell">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{scene.timestep_s:.9g}" integrator="discrete" solver="Newton" cone="elliptic"
          impratio="10" iterations="50" ls_iterations="20"/>
  <visual>
    <global offwidth="{offw}" offheight="{offh}"/>
    <map znear="0.01" zfar="20"/>
    <quality shadowsize="0" offsamples="0" numslices="48" numstacks="32"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.05 0.05 0.05"/>
  </visual>
  <statistic extent="1" center="0.3 0 0"/>
  <default>
    <default class="hand"><geom contype="1" conaffinity="1" condim="4" friction="1 0.005 0.0001"/></default>
    <default class="pad"><geom contype="1" conaffinity="1" condim="4" friction="1 0.005 0.0001"
                               solref="0.004 1"/></default>
    <default class="grey"><geom contype="0" conaffinity="0" rgba="{GREY_RGBA}"/></default>
  </default>
  <asset>
    <texture name="table_tex" type="2d" builtin="flat" mark="random" random="0.03" width="256"
             height="256" rgb1="0.62 0.60 0.56" markrgb="0.52 0.50 0.47"/>
    <material name="table_mat" texture="table_tex" texrepeat="4 4" specular="0.1"/>
    {obj_assets}
  </asset>
  <worldbody>
    <light name="top" pos="0.3 0 1.2" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"
           castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.1" pos="0 0 -0.75" rgba="0.35 0.35 0.36 1"
          contype="0" conaffinity="0"/>
    <geom name="table" type="box" size="0.45 0.45 0.025" pos="0.3 0 -0.025" material="table_mat"
          contype="1" conaffinity="1" condim="4" friction="0.6 0.005 0.0001"/>
    <body name="arm_x" gravcomp="1">
      <joint name="arm_x" armature="1000" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
      <body name="arm_y" gravcomp="1">
        <joint name="arm_y" armature="1000" type="slide" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
        <body name="arm_z" gravcomp="1">
          <joint name="arm_z" armature="1000" type="slide" axis="0 0 1"/>
          <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
          <body name="hand" gravcomp="1">
            <joint name="arm_r" armature="100" type="hinge" axis="0 0 1"/>
            <inertial pos="0 0 0.1" mass="0.5" diaginertia="0.001 0.001 0.001"/>
            <geom name="palm" type="box" size="{_f(px, py, pz)}" pos="{_f(0, 0, h.hinge_z_m + pz)}"
                  class="grey"/>
            <geom name="arm_column" type="cylinder" size="0.03 0.15"
                  pos="{_f(0, 0, h.hinge_z_m + 2 * pz + 0.15)}" class="grey"/>
            <geom name="camera_case" type="box" size="0.021 0.012 0.0105"
                  pos="{_f(cam.pos_m[0], cam.pos_m[1] - 0.013, cam.pos_m[2] + 0.005)}" class="grey"/>
            <camera name="d405" pos="{_f(*cam.pos_m)}" xyaxes="{_f(*cam.xyaxes())}"
                    resolution="{image.width} {image.height}" sensorsize="{image.width} {image.height}"
                    focalpixel="{_f(image.fx, image.fy)}" principalpixel="{principal}"/>
            {fingers}
          </body>
        </body>
      </body>
    </body>
    {obj_body}
  </worldbody>
  <tendon>
    {tendons}
  </tendon>
  <actuator>
    {actuators}
  </actuator>
  <sensor>
    {sensors}
  </sensor>
</mujoco>
"""
