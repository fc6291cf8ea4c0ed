"""The naive full-frame reference of the same method: every mask frame-sized, contact from
frame-sized dilations, optical flow on whole frames, deprojection point by point.

It is slow on purpose and kept simple so it can serve as the oracle: the benchmark times it
beside the region-of-interest pipeline and a test checks both agree within stated tolerances.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from vfgrasp_bt.core.perception.colour_model import ObjectModel
from vfgrasp_bt.core.perception.contact import Contact, FingerContact, band_kernel
from vfgrasp_bt.core.perception.geometry import region_moments
from vfgrasp_bt.core.perception.ifg import INDEX_NAMES, IfGThresholds, IfGValues, ifg1_value, ifg2_value, ifg4_value
from vfgrasp_bt.core.perception.pipeline import Observation
from vfgrasp_bt.core.perception.segmentation import (
    FingerObservation,
    HandObservation,
    ObjectObservation,
    ellipse_kernel,
    split_column,
)
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.perception.tracking import TrackStep, lk_params, mask_kernel, on_object, seed_points
from vfgrasp_bt.core.types import FINGERS, HAND_APPEARANCE, Frame, HandAppearance


class NaivePerceiver:
    """Full-frame hand, object and contact (same outputs as `Perceiver`, roi = the whole frame)."""

    def __init__(self, settings: PerceptionSettings | None = None, hand: HandAppearance = HAND_APPEARANCE):
        self.settings = settings or PerceptionSettings()
        self.hand = hand

    def observe(self, frame: Frame, model: ObjectModel | None) -> Observation:
        s = self.settings
        h, w = frame.shape
        full = (0, 0, w, h)
        hsv = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2HSV)
        hand = cv2.inRange(hsv, self.hand.hsv_low, self.hand.hsv_high)
        split = split_column(w, s)
        fingers = {}
        finger_masks = {}
        for name in FINGERS:
            m = hand.copy()
            if name == "left":
                m[:, split:] = 0
            else:
                m[:, :split] = 0
            finger_masks[name] = m
            area, cx, cy, _ = region_moments(m)
            if area < max(1.0, s.min_finger_area_px):
                fingers[name] = FingerObservation(name, None, 0.0, None, None, m, full)
                continue
            contours, _ = cv2.findContours(m, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
            contour = max(contours, key=cv2.contourArea)
            bbox = tuple(int(b) for b in cv2.boundingRect(m))
            fingers[name] = FingerObservation(name, (cx, cy), area, contour, bbox, m, full)  # type: ignore[arg-type]
        hand_obs = HandObservation(fingers, sum(f.area_px for f in fingers.values()))
        if model is None:
            return Observation(hand_obs, None, None, frame.index, frame.timestamp_s)
        omask = model.mask(hsv, frame.depth_m() if model.depth is not None else None)
        if s.morph_kernel_px > 1:
            omask = cv2.morphologyEx(omask, cv2.MORPH_OPEN, ellipse_kernel(s.morph_kernel_px))
        contours, _ = cv2.findContours(omask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        obj = None
        if contours:
            areas = [cv2.contourArea(c) for c in contours]
            best = int(np.argmax(areas))
            if areas[best] >= s.min_object_area_px:
                filled = np.zeros_like(omask)
                cv2.drawContours(filled, contours, best, 255, thickness=cv2.FILLED)
                area, cx, cy, angle = region_moments(filled)
                obj = ObjectObservation(filled, full, contours[best], (cx, cy), area, angle,
                                        tuple(int(b) for b in cv2.boundingRect(contours[best])))  # type: ignore[arg-type]
        per = {}
        for name in FINGERS:
            px = 0
            if obj is not None:
                band = finger_masks[name]
                if s.contact_tolerance_px > 0:
                    band = cv2.dilate(band, band_kernel(s.contact_tolerance_px))
                px = int(cv2.countNonZero(cv2.bitwise_and(band, obj.mask)))
            per[name] = FingerContact(px, px > s.contact_threshold_px)
        con = Contact(per, s.contact_tolerance_px, s.contact_threshold_px)
        return Observation(hand_obs, obj, con, frame.index, frame.timestamp_s)


class NaivePointTracker:
    """Whole-frame Lucas-Kanade, point-by-point depth lookup and deprojection."""

    def __init__(self, settings: PerceptionSettings | None = None):
        self.settings = settings or PerceptionSettings()
        self._grey: np.ndarray | None = None
        self._points: list[tuple[float, float]] = []
        self._xyz: list[tuple[float, float, float] | None] = []

    def _lift(self, frame: Frame, u: float, v: float, obj: ObjectObservation | None
              ) -> tuple[float, float, float] | None:
        s = self.settings
        h, w = frame.depth.shape
        iu, iv = round(u), round(v)
        if not (0 <= iu < w and 0 <= iv < h):
            return None
        if obj is not None and obj.full_mask((h, w))[iv, iu] == 0:
            return None
        z = float(frame.depth[iv, iu]) * frame.depth_scale_m
        if z <= 0 or z < s.depth_min_mm / 1000.0 or z > s.depth_max_mm / 1000.0:
            return None
        x, y, z = frame.intrinsics.deproject(u, v, z)
        return (x * 1000.0, y * 1000.0, z * 1000.0)

    def seed(self, frame: Frame, obj: ObjectObservation) -> None:
        pts = seed_points(obj, self.settings.track_points, self.settings.contour_point_share)
        self._points = [(float(u), float(v)) for u, v in pts]
        self._xyz = [self._lift(frame, u, v, obj) for u, v in self._points]
        self._grey = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2GRAY)

    def step(self, frame: Frame, obj: ObjectObservation | None) -> TrackStep:
        if self._grey is None:
            raise RuntimeError("NaivePointTracker.step before seed")
        grey = cv2.cvtColor(frame.color_bgr, cv2.COLOR_BGR2GRAY)
        h, w = grey.shape
        new_pts: list[tuple[float, float]] = []
        new_xyz: list[tuple[float, float, float] | None] = []
        disp = []
        if self._points:
            p0 = np.array(self._points, np.float32).reshape(-1, 1, 2)
            p1, status, err = cv2.calcOpticalFlowPyrLK(self._grey, grey, p0, None, **lk_params(self.settings))
            keep = on_object(obj, p1.reshape(-1, 2), mask_kernel(self.settings)) if obj is not None else None
            for i in range(len(self._points)):
                u, v = float(p1[i, 0, 0]), float(p1[i, 0, 1])
                if status[i, 0] != 1 or err[i, 0] > self.settings.lk_max_error or not (
                        0 <= u <= w - 1 and 0 <= v <= h - 1) or (keep is not None and not keep[i]):
                    continue
                xyz = self._lift(frame, u, v, obj)
                before = self._xyz[i]
                if xyz is not None and before is not None and \
                        math.dist(xyz, before) <= self.settings.max_point_step_mm:
                    disp.append(math.dist(xyz, before))
                new_pts.append((u, v))
                new_xyz.append(xyz)
        lost = len(self._points) - len(new_pts)
        self._points, self._xyz, self._grey = new_pts, new_xyz, grey
        reseeded = False
        if obj is not None and len(new_pts) < self.settings.reseed_share * self.settings.track_points:
            self.seed(frame, obj)
            reseeded = True
        d = np.array(disp)
        return TrackStep(np.array(self._points, np.float32).reshape(-1, 2), d,
                         float(np.mean(d)) if len(d) else None, lost, reseeded)


class NaiveGraspIndexMonitor:
    """IfG1-IfG4 written out directly, with the full-frame tracker."""

    def __init__(self, thresholds: IfGThresholds, settings: PerceptionSettings | None = None,
                 signed_ifg2: bool = False):
        self.thresholds = thresholds
        self.settings = settings or PerceptionSettings()
        self.signed_ifg2 = signed_ifg2
        self.tracker = NaivePointTracker(self.settings)
        self._prev: Observation | None = None
        self._first: Observation | None = None
        self._history: list[float | None] = []

    def start(self, frame: Frame, obs: Observation) -> None:
        if obs.obj is None:
            raise ValueError("the grasp indices need the object in the first squeeze frame")
        self._prev = self._first = obs
        self._history = []
        self.tracker.seed(frame, obs.obj)

    def update(self, frame: Frame, obs: Observation) -> IfGValues:
        if self._prev is None or self._first is None or self._first.obj is None:
            raise RuntimeError("NaiveGraspIndexMonitor.update before start")
        th, s = self.thresholds, self.settings
        v1 = ifg1_value(self._prev, obs)
        v2 = ifg2_value(self._first.obj.centroid_px, obs.obj.centroid_px, self.signed_ifg2) \
            if obs.obj is not None else None
        step = self.tracker.step(frame, obs.obj)
        v4 = ifg4_value(self._first.hand.area_px, obs.hand.area_px, self._first.obj.area_px)
        self._history.append(v1)
        recent = self._history[-s.ifg1_window_frames:]
        s1 = (len(self._history) > s.ifg1_warmup_frames and len(recent) == s.ifg1_window_frames
              and all(v is not None and v < th.ifg1 for v in recent))
        v3 = step.mean_displacement_mm
        sat = (s1, v2 is not None and v2 > th.ifg2, v3 is not None and v3 > th.ifg3,
               v4 is not None and v4 > th.ifg4)
        fired = next((n for n, ok in zip(INDEX_NAMES, sat, strict=True) if ok), None)
        self._prev = obs
        return IfGValues(v1, v2, v3, v4, sat, fired, th, len(self._history), len(step.points_px))
