"""Offscreen RGB-D rendering of the cell camera: colour and metric depth in one pass (EGL, CPU).

One `mjr_render` + `mjr_readPixels(rgb, depth)` per frame; the depth buffer is reverse-Z and is
converted to metric z along the optical axis (the RealSense convention), docs/simulation.md §2.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from vfgrasp_bt.core.errors import DependencyNotInstalled

LABEL_BACKGROUND, LABEL_TABLE, LABEL_HAND, LABEL_OBJECT, LABEL_ARM = 0, 1, 2, 3, 4
LABEL_NAMES = {LABEL_BACKGROUND: "background", LABEL_TABLE: "table", LABEL_HAND: "hand",
               LABEL_OBJECT: "object", LABEL_ARM: "arm"}
LABEL_COLORS_BGR = {LABEL_BACKGROUND: (0, 0, 0), LABEL_TABLE: (90, 90, 90),
                    LABEL_HAND: (255, 80, 0), LABEL_OBJECT: (0, 200, 255), LABEL_ARM: (200, 200, 200)}


def _mujoco():
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        import mujoco
    except ImportError as e:  # pragma: no cover - mujoco is a dependency
        raise DependencyNotInstalled("the simulated cell needs MuJoCo: pip install mujoco") from e
    return mujoco


@dataclass(frozen=True)
class DepthMap:
    """Reverse-Z buffer -> metres: z = d / (buf + c) (docs/simulation.md §2)."""

    c: float
    d: float
    far_m: float

    @classmethod
    def for_model(cls, model) -> DepthMap:
        extent = float(model.stat.extent)
        n, f = model.vis.map.znear * extent, model.vis.map.zfar * extent
        c = -0.5 * (-(f + n) / (f - n)) - 0.5
        d = -0.5 * (-2.0 * f * n / (f - n))
        return cls(c=c, d=d, far_m=f)

    def metres(self, buf: np.ndarray) -> np.ndarray:
        z = self.d / (buf.astype(np.float64) + self.c)
        z[z >= self.far_m * 0.999] = 0.0
        return z.astype(np.float32)


class CameraRenderer:
    """Renders the model's camera `camera` at width x height; owns its GL context."""

    def __init__(self, model, camera: str, width: int, height: int):
        mj = _mujoco()
        self._mj = mj
        self.model = model
        self.width, self.height = width, height
        self._gl = mj.GLContext(width, height)
        self._gl.make_current()
        self._ctx = mj.MjrContext(model, mj.mjtFontScale.mjFONTSCALE_100)
        mj.mjr_setBuffer(mj.mjtFramebuffer.mjFB_OFFSCREEN, self._ctx)
        # reverse-Z depth (zero = far) keeps millimetre precision at our 0.05-1 m ranges
        self._ctx.readDepthMap = mj.mjtDepthMap.mjDEPTH_ZEROFAR
        self._scene = mj.MjvScene(model, maxgeom=2000)
        self._opt = mj.MjvOption()
        self._cam = mj.MjvCamera()
        self._cam.type = mj.mjtCamera.mjCAMERA_FIXED
        self._cam.fixedcamid = mj.mj_name2id(model, mj.mjtObj.mjOBJ_CAMERA, camera)
        self._viewport = mj.MjrRect(0, 0, width, height)
        self._rgb = np.empty((height, width, 3), dtype=np.uint8)
        self._depth = np.empty((height, width), dtype=np.float32)
        self.depth_map = DepthMap.for_model(model)
        self._closed = False

    def _draw(self, data, segment: bool) -> None:
        mj = self._mj
        self._gl.make_current()
        self._scene.flags[mj.mjtRndFlag.mjRND_SEGMENT] = segment
        self._scene.flags[mj.mjtRndFlag.mjRND_IDCOLOR] = segment
        mj.mjv_updateScene(self.model, data, self._opt, None, self._cam,
                           mj.mjtCatBit.mjCAT_ALL, self._scene)
        mj.mjr_render(self._viewport, self._scene, self._ctx)

    def render(self, data) -> tuple[np.ndarray, np.ndarray]:
        """(colour BGR uint8 (H, W, 3), depth in metres float32 (H, W), 0 = nothing)."""
        self._draw(data, segment=False)
        self._mj.mjr_readPixels(self._rgb, self._depth, self._viewport, self._ctx)
        bgr = np.ascontiguousarray(self._rgb[::-1, :, ::-1])
        depth = self.depth_map.metres(self._depth[::-1])
        return bgr, depth

    def segment(self, data, labels_of_geom: np.ndarray) -> np.ndarray:
        """Per-pixel labels (uint8, LABEL_*); `labels_of_geom[g]` labels geom g, flexes are objects."""
        mj = self._mj
        self._draw(data, segment=True)
        self._mj.mjr_readPixels(self._rgb, None, self._viewport, self._ctx)
        rgb = self._rgb[::-1].astype(np.int64)
        ids = rgb[..., 0] + rgb[..., 1] * 256 + rgb[..., 2] * 65536 - 1
        out = np.zeros((self.height, self.width), dtype=np.uint8)
        for seg_id in np.unique(ids):
            if seg_id < 0 or seg_id >= self._scene.ngeom:
                continue
            g = self._scene.geoms[int(seg_id)]
            if g.objtype == mj.mjtObj.mjOBJ_GEOM:
                label = int(labels_of_geom[g.objid])
            elif g.objtype == mj.mjtObj.mjOBJ_FLEX:
                label = LABEL_OBJECT
            else:
                continue
            out[ids == seg_id] = label
        self._scene.flags[mj.mjtRndFlag.mjRND_SEGMENT] = False
        self._scene.flags[mj.mjtRndFlag.mjRND_IDCOLOR] = False
        return out

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._ctx.free()
            self._gl.free()
