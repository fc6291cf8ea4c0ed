"""A reproducible synthetic eye-in-hand RGB-D scene: textured table, two hand-coloured fingers that
close along the image x axis, and a textured object that translates, rotates and squashes.

Geometry is in metres in the camera frame (x right, y down, z forward) and projected with
D405-like pinhole intrinsics, so the same scene renders at any resolution and tests can compute
analytic pixel values. The object is drawn over the fingers (a soft object bulging over them
hides finger pixels, which is what IfG4 measures). Used by tests, the perception benchmark and
the mock camera.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import cv2
import numpy as np

from vfgrasp_bt.core.types import FINGERS, HAND_APPEARANCE, Frame, HandAppearance, Intrinsics

D405_HFOV_DEG = 87.0
D405_DEPTH_SCALE_M = 1e-4
_BANK = 4  # noise patterns cycled by frame index


def d405_intrinsics(width: int, height: int) -> Intrinsics:
    """Pinhole intrinsics with the D405's horizontal field of view, square pixels, centred."""
    fx = width * 0.5 / math.tan(math.radians(D405_HFOV_DEG) / 2.0)
    return Intrinsics(width, height, fx, fx, (width - 1) / 2.0, (height - 1) / 2.0)


@dataclass(frozen=True)
class ObjectSpec:
    """The object's shape (`ellipse` or `box`), size, colours and texture."""

    shape: str = "ellipse"
    half_width_m: float = 0.02
    half_height_m: float = 0.015
    colors_bgr: tuple[tuple[int, int, int], ...] = ((40, 140, 230),)
    texture_contrast: float = 0.4
    texture_scale_m: float = 0.0015
    dome_m: float = 0.0


@dataclass(frozen=True)
class ObjectState:
    """Pose of the object: centre (m, camera frame), surface depth z (m), rotation, squash.

    `squash` in [0, 1) narrows the object along its own x axis by (1 - squash) and widens it along
    y by (1 + bulge * squash), like a soft object pressed between the fingers.
    """

    x_m: float = 0.0
    y_m: float = 0.0
    z_m: float = 0.13
    angle_deg: float = 0.0
    squash: float = 0.0
    bulge: float = 0.5

    def moved(self, dx_m: float = 0.0, dy_m: float = 0.0, dz_m: float = 0.0, dangle_deg: float = 0.0,
              squash: float | None = None) -> ObjectState:
        return replace(self, x_m=self.x_m + dx_m, y_m=self.y_m + dy_m, z_m=self.z_m + dz_m,
                       angle_deg=self.angle_deg + dangle_deg,
                       squash=self.squash if squash is None else squash)


@dataclass(frozen=True)
class HandGeometry:
    """Two vertical fingers hanging from a palm band at the image top; metres in the finger plane."""

    finger_width_m: float = 0.016
    open_half_gap_m: float = 0.05
    closed_half_gap_m: float = 0.0
    tip_y_m: float = 0.012
    depth_m: float = 0.135
    palm_depth_m: float = 0.09
    palm_height_share: float = 0.08
    palm_bgr: tuple[int, int, int] = (95, 95, 95)


@dataclass(frozen=True)
class SceneTruth:
    """Ground truth of one rendered frame: per-finger visible masks and the object mask."""

    finger_masks: dict[str, np.ndarray]
    object_mask: np.ndarray | None


@dataclass
class SyntheticScene:
    """Renders `Frame`s of the eye-in-hand scene; everything random comes from `seed`."""

    width: int = 848
    height: int = 480
    seed: int = 0
    obj: ObjectSpec = field(default_factory=ObjectSpec)
    hand_geometry: HandGeometry = field(default_factory=HandGeometry)
    hand: HandAppearance = HAND_APPEARANCE
    table_bgr: tuple[int, int, int] = (150, 160, 165)
    table_depth_m: float = 0.2
    table_texture: float = 0.12
    color_noise: int = 2
    depth_noise_units: int = 3
    depth_hole_share: float = 0.0

    def __post_init__(self) -> None:
        self.intrinsics = d405_intrinsics(self.width, self.height)
        rng = np.random.default_rng(self.seed)
        h, w = self.height, self.width
        tex = _smooth_noise(rng, (h, w), max(2.0, w / 120.0))
        tex += 0.5 * _smooth_noise(rng, (h, w), max(1.0, w / 400.0))
        tex = (tex - tex.min()) / max(1e-6, float(np.ptp(tex)))
        shade = 1.0 - self.table_texture + 2.0 * self.table_texture * tex
        table = np.clip(np.asarray(self.table_bgr, np.float32) * shade[..., None], 0, 255)
        self._table = table.astype(np.uint8)
        self._table_depth = np.full((h, w), round(self.table_depth_m / D405_DEPTH_SCALE_M), np.uint16)
        amp = max(0, self.color_noise)
        self._noise = [(rng.integers(0, amp + 1, (h, w, 3), dtype=np.uint8),
                        rng.integers(0, amp + 1, (h, w, 3), dtype=np.uint8)) for _ in range(_BANK)]
        damp = max(0, self.depth_noise_units)
        self._depth_noise = [(rng.integers(0, damp + 1, (h, w), dtype=np.uint16),
                              rng.integers(0, damp + 1, (h, w), dtype=np.uint16)) for _ in range(_BANK)]
        self._holes = [self._hole_mask(rng) for _ in range(_BANK)] if self.depth_hole_share > 0 else None
        self._texture, self._texture_height, self._tex_ppm = self._object_texture(rng)

    def _hole_mask(self, rng: np.random.Generator) -> np.ndarray:
        blobs = _smooth_noise(rng, (self.height, self.width), max(1.5, self.width / 300.0))
        return blobs > np.quantile(blobs, 1.0 - self.depth_hole_share)

    def _object_texture(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, float]:
        spec = self.obj
        ppm = 2.0 * self.intrinsics.fx / 0.1  # texture pixels per metre: finer than any view
        # room for squash widening along y (1 + bulge * squash <= 2)
        tw = max(8, math.ceil(2 * spec.half_width_m * ppm) + 2)
        th = max(8, math.ceil(2 * spec.half_height_m * ppm * 2.0) + 2)
        lum = _smooth_noise(rng, (th, tw), max(1.0, spec.texture_scale_m * ppm / 2.0))
        lum = (lum - lum.min()) / max(1e-6, float(np.ptp(lum)))
        factor = 1.0 - spec.texture_contrast * lum  # darken only: hue is kept
        colors = np.asarray(spec.colors_bgr, np.float32)
        if len(colors) > 1:
            fields = np.stack([_smooth_noise(rng, (th, tw), max(2.0, tw / 6.0)) for _ in colors])
            base = colors[np.argmax(fields, axis=0)]
        else:
            base = np.broadcast_to(colors[0], (th, tw, 3))
        tex = np.clip(base * factor[..., None], 0, 255).astype(np.uint8)
        yy, xx = np.mgrid[0:th, 0:tw].astype(np.float32)
        rx = (xx - (tw - 1) / 2.0) / (spec.half_width_m * ppm)
        ry = (yy - (th - 1) / 2.0) / (spec.half_height_m * ppm)
        if spec.shape == "box":
            inside = (np.abs(rx) <= 1.0) & (np.abs(ry) <= 1.0)
            height_m = np.where(inside, spec.dome_m, 0.0)
        elif spec.shape == "ellipse":
            r2 = rx * rx + ry * ry
            inside = r2 <= 1.0
            height_m = spec.dome_m * np.sqrt(np.clip(1.0 - r2, 0.0, 1.0))
        else:
            raise ValueError(f"unknown object shape '{spec.shape}' (expected ellipse or box)")
        tex[~inside] = 0
        alpha = inside.astype(np.uint8) * 255
        return np.dstack([tex, alpha]), height_m.astype(np.float32), ppm

    def half_gap_m(self, closure: float) -> float:
        g = self.hand_geometry
        c = min(1.0, max(0.0, closure))
        return g.open_half_gap_m * (1.0 - c) + g.closed_half_gap_m * c

    def finger_rect_px(self, finger: str, closure: float) -> tuple[int, int, int, int]:
        """(x0, y0, x1, y1) of a finger's rectangle in pixels (x1, y1 exclusive), before occlusion."""
        g, k = self.hand_geometry, self.intrinsics
        gap = self.half_gap_m(closure)
        if finger == "left":
            xa, xb = -gap - g.finger_width_m, -gap
        elif finger == "right":
            xa, xb = gap, gap + g.finger_width_m
        else:
            raise ValueError(f"unknown finger '{finger}' (expected left or right)")
        x0 = round(k.fx * xa / g.depth_m + k.ppx)
        x1 = round(k.fx * xb / g.depth_m + k.ppx)
        y0 = round(self.height * g.palm_height_share)
        y1 = round(k.fy * g.tip_y_m / g.depth_m + k.ppy)
        return (max(0, x0), y0, min(self.width, x1), y1)

    def object_scale_px(self, state: ObjectState) -> float:
        """Image pixels per metre of the object surface at its depth."""
        return self.intrinsics.fx / state.z_m

    def object_centre_px(self, state: ObjectState) -> tuple[float, float]:
        return self.intrinsics.project(state.x_m, state.y_m, state.z_m)

    def contact_closure(self, state: ObjectState) -> float:
        """Closure at which the fingers' inner edges reach the object's x extent in the image."""
        spec, g = self.obj, self.hand_geometry
        a = spec.half_width_m * (1.0 - state.squash)
        b = spec.half_height_m * (1.0 + state.bulge * state.squash)
        t = math.radians(state.angle_deg)
        if spec.shape == "box":
            ext = a * abs(math.cos(t)) + b * abs(math.sin(t))
        else:
            ext = math.hypot(a * math.cos(t), b * math.sin(t))
        gap = ext * g.depth_m / state.z_m  # the same image width in the finger plane
        span = g.open_half_gap_m - g.closed_half_gap_m
        return min(1.0, max(0.0, (g.open_half_gap_m - gap) / span))

    def _object_affine(self, state: ObjectState) -> np.ndarray:
        """2x3 affine mapping texture pixels to image pixels."""
        s = self.object_scale_px(state) / self._tex_ppm
        t = math.radians(state.angle_deg)
        sx = s * (1.0 - state.squash)
        sy = s * (1.0 + state.bulge * state.squash)
        c, n = math.cos(t), math.sin(t)
        lin = np.array([[c * sx, -n * sy], [n * sx, c * sy]])
        th, tw = self._texture.shape[:2]
        centre_tex = np.array([(tw - 1) / 2.0, (th - 1) / 2.0])
        u, v = self.object_centre_px(state)
        off = np.array([u, v]) - lin @ centre_tex
        return np.hstack([lin, off[:, None]])

    def _render_object(self, state: ObjectState) -> tuple[tuple[int, int, int, int], np.ndarray,
                                                          np.ndarray, np.ndarray] | None:
        m = self._object_affine(state)
        th, tw = self._texture.shape[:2]
        corners = np.array([[0, 0, 1], [tw, 0, 1], [0, th, 1], [tw, th, 1]], np.float64) @ m.T
        x0 = max(0, math.floor(corners[:, 0].min()) - 1)
        y0 = max(0, math.floor(corners[:, 1].min()) - 1)
        x1 = min(self.width, math.ceil(corners[:, 0].max()) + 2)
        y1 = min(self.height, math.ceil(corners[:, 1].max()) + 2)
        if x1 <= x0 or y1 <= y0:
            return None
        m_roi = m.copy()
        m_roi[:, 2] -= (x0, y0)
        size = (x1 - x0, y1 - y0)
        rgba = cv2.warpAffine(self._texture, m_roi, size, flags=cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        alpha = cv2.warpAffine(self._texture[..., 3], m_roi, size, flags=cv2.INTER_NEAREST,
                               borderMode=cv2.BORDER_CONSTANT, borderValue=0) > 0
        height = cv2.warpAffine(self._texture_height, m_roi, size, flags=cv2.INTER_LINEAR,
                                borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        a = rgba[..., 3:4].astype(np.float32) / 255.0
        a[a == 0] = 1.0  # linear blending of the darkened border pixels: undo premultiplication
        color = np.clip(rgba[..., :3].astype(np.float32) / a, 0, 255).astype(np.uint8)
        depth_m = state.z_m - height
        return (x0, y0, x1, y1), color, alpha, depth_m

    def render(self, closure: dict[str, float] | float = 0.0, object_state: ObjectState | None = None,
               index: int = 0, timestamp_s: float = 0.0) -> Frame:
        """One RGB-D frame; `closure` per finger in [0, 1] (0 open), `object_state` None = no object."""
        frame, _ = self._render(closure, object_state, index, timestamp_s, want_truth=False)
        return frame

    def render_with_truth(self, closure: dict[str, float] | float = 0.0,
                          object_state: ObjectState | None = None, index: int = 0,
                          timestamp_s: float = 0.0) -> tuple[Frame, SceneTruth]:
        frame, truth = self._render(closure, object_state, index, timestamp_s, want_truth=True)
        assert truth is not None
        return frame, truth

    def _render(self, closure: dict[str, float] | float, object_state: ObjectState | None, index: int,
                timestamp_s: float, want_truth: bool) -> tuple[Frame, SceneTruth | None]:
        closures = closure if isinstance(closure, dict) else dict.fromkeys(FINGERS, float(closure))
        color = self._table.copy()
        depth = self._table_depth.copy()
        g = self.hand_geometry
        palm_y = round(self.height * g.palm_height_share)
        color[:palm_y] = g.palm_bgr
        depth[:palm_y] = round(g.palm_depth_m / D405_DEPTH_SCALE_M)
        finger_depth = round(g.depth_m / D405_DEPTH_SCALE_M)
        rects = {}
        for name in FINGERS:
            x0, y0, x1, y1 = rects[name] = self.finger_rect_px(name, closures.get(name, 0.0))
            if x1 > x0 and y1 > y0:
                color[y0:y1, x0:x1] = self.hand.color_bgr
                depth[y0:y1, x0:x1] = finger_depth
        obj = self._render_object(object_state) if object_state is not None else None
        if obj is not None:
            (x0, y0, x1, y1), ocol, alpha, odepth = obj
            color[y0:y1, x0:x1][alpha] = ocol[alpha]
            dunits = np.round(odepth / D405_DEPTH_SCALE_M).astype(np.uint16)
            depth[y0:y1, x0:x1][alpha] = dunits[alpha]
        bank = index % _BANK
        plus, minus = self._noise[bank]
        cv2.add(color, plus, dst=color)
        cv2.subtract(color, minus, dst=color)
        dplus, dminus = self._depth_noise[bank]
        cv2.add(depth, dplus, dst=depth)
        cv2.subtract(depth, dminus, dst=depth)
        if self._holes is not None:
            depth[self._holes[bank]] = 0
        frame = Frame(color, depth, D405_DEPTH_SCALE_M, self.intrinsics, float(timestamp_s), int(index))
        if not want_truth:
            return frame, None
        obj_mask = None
        if obj is not None:
            (x0, y0, x1, y1), _, alpha, _ = obj
            obj_mask = np.zeros((self.height, self.width), bool)
            obj_mask[y0:y1, x0:x1] = alpha
        fingers = {}
        for name, (x0, y0, x1, y1) in rects.items():
            m = np.zeros((self.height, self.width), bool)
            m[y0:y1, x0:x1] = True
            if obj_mask is not None:
                m &= ~obj_mask
            fingers[name] = m
        return frame, SceneTruth(fingers, obj_mask)


@dataclass(frozen=True)
class SqueezeStep:
    closure: dict[str, float]
    object_state: ObjectState


def squeeze_script(scene: SyntheticScene, n_frames: int, start: ObjectState | None = None,
                   start_closure: float = 0.0, speed_per_frame: float = 0.01, max_squash: float = 0.25,
                   press_closure: float = 0.0, drift_px_per_frame: float = 0.0,
                   turn_deg_per_frame: float = 0.0) -> list[SqueezeStep]:
    """A deterministic squeeze: the fingers close at a constant rate from `start_closure`; once
    they reach the object it squashes (a soft object) up to `max_squash`, the fingers following
    its narrowing edge and pressing `press_closure` into it (the object bulges over them). Once
    fully squashed the object drifts along x and turns (slipping), if asked."""
    state = start or ObjectState()
    steps = []
    c = start_closure
    squash = state.squash
    for _ in range(n_frames):
        c_next = c + speed_per_frame
        edge = scene.contact_closure(replace(state, squash=squash)) + press_closure
        if c_next > edge:
            squash = min(max_squash, squash + speed_per_frame * 1.5)
            edge = scene.contact_closure(replace(state, squash=squash)) + press_closure
            c_next = max(c, min(c_next, edge))
        if squash >= max_squash and c_next >= edge:
            state = state.moved(dx_m=drift_px_per_frame / scene.object_scale_px(state),
                                dangle_deg=turn_deg_per_frame)
        c = c_next
        state = replace(state, squash=squash)
        steps.append(SqueezeStep({"left": c, "right": c}, state))
    return steps


def _smooth_noise(rng: np.random.Generator, shape: tuple[int, int], sigma_px: float) -> np.ndarray:
    """Band-limited noise: a coarse random grid upsampled with cubic interpolation."""
    h, w = shape
    step = max(1.0, sigma_px * 2.0)
    gh, gw = int(h / step) + 3, int(w / step) + 3
    grid = rng.random((gh, gw)).astype(np.float32)
    big = cv2.resize(grid, (int(gw * step), int(gh * step)), interpolation=cv2.INTER_CUBIC)
    return np.ascontiguousarray(big[:h, :w])
