"""Geometry on masks and depth: rectangles, moments (centroid, area, orientation, elongation),
contour PCA, vectorised deprojection, depth sampling, and the object's width along the
finger-closing axis.

Angles are in image coordinates (x right, y down), degrees in (-90, 90]: a principal axis has a
180-degree ambiguity, so differences are unwrapped with `axis_angle_diff_deg`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import cv2
import numpy as np

from vfgrasp_bt.core.types import Frame, Intrinsics

if TYPE_CHECKING:
    from vfgrasp_bt.core.camera_mount import CameraInHand
    from vfgrasp_bt.core.perception.segmentation import ObjectObservation

Rect = tuple[int, int, int, int]
"""(x0, y0, x1, y1) in pixels, x1 and y1 exclusive."""


def clip_rect(rect: Rect, width: int, height: int) -> Rect:
    x0, y0, x1, y1 = rect
    return (max(0, x0), max(0, y0), min(width, x1), min(height, y1))


def expand_rect(rect: Rect, margin: int, width: int, height: int) -> Rect:
    x0, y0, x1, y1 = rect
    return clip_rect((x0 - margin, y0 - margin, x1 + margin, y1 + margin), width, height)


def union_rect(a: Rect, b: Rect) -> Rect:
    return (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))


def intersect_rect(a: Rect, b: Rect) -> Rect | None:
    r = (max(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), min(a[3], b[3]))
    return r if r[2] > r[0] and r[3] > r[1] else None


def bbox_to_rect(bbox: tuple[int, int, int, int]) -> Rect:
    x, y, w, h = bbox
    return (x, y, x + w, y + h)


def crop_to(mask: np.ndarray, mask_rect: Rect, target: Rect) -> np.ndarray:
    """The part of `mask` (covering `mask_rect`) inside `target`, zero where `mask` has no data."""
    out = np.zeros((target[3] - target[1], target[2] - target[0]), np.uint8)
    inter = intersect_rect(mask_rect, target)
    if inter is not None:
        x0, y0, x1, y1 = inter
        out[y0 - target[1]:y1 - target[1], x0 - target[0]:x1 - target[0]] = \
            mask[y0 - mask_rect[1]:y1 - mask_rect[1], x0 - mask_rect[0]:x1 - mask_rect[0]]
    return out


def mask_at(mask: np.ndarray, origin: tuple[int, int], pts: np.ndarray) -> np.ndarray:
    """Whether each frame point (N, 2) px lands, at its nearest pixel, on a set pixel of `mask`, whose
    pixel (0, 0) is the frame's `origin` (x, y). A point off the mask (or not finite) is not on it:
    a region's pixel grid or contour can reach its rectangle's edge, where rounding steps past it."""
    pts = np.asarray(pts, np.float64).reshape(-1, 2)
    out = np.zeros(len(pts), bool)
    finite = np.isfinite(pts).all(axis=1)
    u = np.zeros(len(pts), np.intp)
    v = np.zeros(len(pts), np.intp)
    u[finite] = np.rint(pts[finite, 0]).astype(np.intp) - int(origin[0])
    v[finite] = np.rint(pts[finite, 1]).astype(np.intp) - int(origin[1])
    h, w = mask.shape[:2]
    inside = finite & (u >= 0) & (u < w) & (v >= 0) & (v < h)
    out[inside] = mask[v[inside], u[inside]] > 0
    return out


def orientation_from_moments(m: dict[str, float]) -> float:
    """Principal-axis angle (deg, (-90, 90]) of a region from its second-order central moments."""
    angle = 0.5 * math.degrees(math.atan2(2.0 * m["mu11"], m["mu20"] - m["mu02"]))
    return wrap_axis_deg(angle)


def region_moments(mask: np.ndarray, offset: tuple[int, int] = (0, 0)) -> tuple[float, float, float, float]:
    """(area px^2, centroid x, centroid y, orientation deg) of a binary mask; area 0 when empty."""
    m = cv2.moments(mask, binaryImage=True)
    area = m["m00"]
    if area <= 0:
        return 0.0, math.nan, math.nan, 0.0
    return (float(area), m["m10"] / area + offset[0], m["m01"] / area + offset[1],
            orientation_from_moments(m))


def region_elongation(mask: np.ndarray) -> float:
    """Major / minor axis ratio of a binary mask from its second-order moments (1: round or empty)."""
    m = cv2.moments(mask, binaryImage=True)
    if m["m00"] <= 0:
        return 1.0
    a, b, c = m["mu20"], m["mu11"], m["mu02"]
    root = math.sqrt(max(0.0, ((a - c) / 2) ** 2 + b * b))
    major, minor = (a + c) / 2 + root, (a + c) / 2 - root
    return math.sqrt(major / minor) if minor > 1e-9 else math.inf


def orientation_pca(contour: np.ndarray) -> float:
    """Angle (deg, (-90, 90]) of the first principal axis of the contour points (the paper's form)."""
    pts = contour.reshape(-1, 2).astype(np.float64)
    if len(pts) < 2:
        return 0.0
    c = np.cov(pts, rowvar=False)
    angle = 0.5 * math.degrees(math.atan2(2.0 * c[0, 1], c[0, 0] - c[1, 1]))
    return wrap_axis_deg(angle)


def wrap_axis_deg(angle_deg: float) -> float:
    """An axis angle mapped into (-90, 90]."""
    a = math.fmod(angle_deg, 180.0)
    if a <= -90.0:
        a += 180.0
    elif a > 90.0:
        a -= 180.0
    return a


def axis_angle_diff_deg(a_deg: float, b_deg: float) -> float:
    """a - b for axis angles, unwrapped into (-90, 90] (an axis turned 180 deg is the same axis)."""
    return wrap_axis_deg(a_deg - b_deg)


def deproject(uv: np.ndarray, z_m: np.ndarray, intrinsics: Intrinsics) -> np.ndarray:
    """Pixels (N, 2) at depths z (N,) metres -> camera-frame points (N, 3) metres, vectorised.

    Ignores lens distortion, like `Intrinsics.deproject` (the D405 reports zero coefficients).
    """
    uv = np.asarray(uv, np.float64).reshape(-1, 2)
    z = np.asarray(z_m, np.float64).reshape(-1)
    out = np.empty((len(z), 3))
    out[:, 0] = (uv[:, 0] - intrinsics.ppx) * z / intrinsics.fx
    out[:, 1] = (uv[:, 1] - intrinsics.ppy) * z / intrinsics.fy
    out[:, 2] = z
    return out


def sample_depth_m(frame: Frame, uv: np.ndarray, depth_min_m: float = 0.0,
                   depth_max_m: float = math.inf) -> tuple[np.ndarray, np.ndarray]:
    """Depth (m) at the nearest pixel of each (u, v) and whether it is a valid reading.

    Points outside the image, with no depth (0) or outside [depth_min_m, depth_max_m] are invalid;
    their depth is returned as 0 (never NaN).
    """
    uv = np.asarray(uv).reshape(-1, 2)
    h, w = frame.depth.shape
    u = np.rint(uv[:, 0]).astype(np.intp)
    v = np.rint(uv[:, 1]).astype(np.intp)
    inside = (u >= 0) & (u < w) & (v >= 0) & (v < h)
    z = np.zeros(len(uv))
    z[inside] = frame.depth[v[inside], u[inside]] * frame.depth_scale_m
    valid = inside & (z > 0) & (z >= depth_min_m) & (z <= depth_max_m)
    z[~valid] = 0.0
    return z, valid


def object_depth_pixels(frame: Frame, obs: ObjectObservation) -> tuple[np.ndarray, np.ndarray]:
    """The object's mask pixels (N, 2 as frame u, v) that have a valid depth, and those depths (m)."""
    ys, xs = np.nonzero(obs.mask)
    uv = np.column_stack([xs + obs.roi[0], ys + obs.roi[1]])
    z, valid = sample_depth_m(frame, uv)
    return uv[valid], z[valid]


def top_cap_mm(frame: Frame, obs: ObjectObservation, mount: CameraInHand, cap_share: float,
               low_percentile: float = 2.0, min_points: int = 10) -> tuple[np.ndarray, float, float, int] | None:
    """The item's top cap in the hand frame: its depth points (mm) within `cap_share` of its height from
    its top, the height running from the `low_percentile` to the 98th percentile of hand z (all points
    when fewer than 5 are in the cap). Returns (cap points, low z, top z, depth points); None with
    fewer than `min_points`. An oblique camera sees the far side only above its grazing line; the top
    cap it sees whole."""
    uv, z = object_depth_pixels(frame, obs)
    if len(z) < min_points:
        return None
    points = mount.pixels_to_hand_mm(frame.intrinsics, uv, z)
    low_z, top_z = np.percentile(points[:, 2], [low_percentile, 98.0])
    cap = points[points[:, 2] >= top_z - cap_share * (top_z - low_z)]
    return (cap if len(cap) >= 5 else points), float(low_z), float(top_z), len(z)


def object_width_mm(frame: Frame, obs: ObjectObservation, row_share: float = 0.9) -> float | None:
    """The object's width along the finger-closing axis (image x) in mm, or None without depth.

    The width in pixels is the `row_share` quantile of the per-row extents of the object mask
    (robust to a ragged edge), converted to metres at the median valid depth of the object.
    """
    mask = obs.mask
    rows = np.flatnonzero(mask.any(axis=1))
    if rows.size == 0:
        return None
    sub = mask[rows] > 0
    first = sub.argmax(axis=1)
    last = sub.shape[1] - 1 - sub[:, ::-1].argmax(axis=1)
    extents = last - first + 1
    width_px = float(np.quantile(extents, row_share))
    x0, y0, x1, y1 = obs.roi
    depth = frame.depth[y0:y1, x0:x1][mask > 0]
    depth = depth[depth > 0]
    if depth.size == 0:
        return None
    z_m = float(np.median(depth)) * frame.depth_scale_m
    return width_px * z_m / frame.intrinsics.fx * 1000.0
