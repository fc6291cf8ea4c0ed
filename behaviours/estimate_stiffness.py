"""`estimate_stiffness`: a short exploratory squeeze after contact, then Hooke's law by least squares.

Method B's recognition on the two-finger cell: from the contact closure, both fingers close in
small steps; after each step settles, the force (the cell's force source) and the deformation
(the fingers' travel since contact, or the object's width from depth) are recorded. The fit gives
the stiffness k (N/mm), the contact geometry from the image gives an effective Young's modulus
E = k L / A, and the modulus gives a class. A poor fit is refused, with the reason, and the
behaviour fails so that a recipe can fall back (e.g. to the visual squeeze).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from py_trees.common import Status

from vfgrasp_bt import keys as K
from vfgrasp_bt import stiffness as S
from vfgrasp_bt.perception.geometry import object_width_mm

from ._common import closures
from .base import AsyncAction, Param

# T-42-like finger of the simulated cell: fingertip pad travel per unit closure (mm); see force_hold.
DEFAULT_TRAVEL_MM_PER_CLOSURE = 60.0
LOAD_RISE_N = 0.03  # force rise that marks the pads loading the object


class EstimateStiffness(AsyncAction):
    """Squeeze in small steps from contact, fit force against deformation (Hooke's law, least
    squares, residual and R^2), and write the stiffness (N/mm), an effective Young's modulus (Pa)
    and a class (soft / medium / hard) to the blackboard. Stops a probe at a force or deformation
    limit so it cannot damage the product; refuses (fails) on a poor fit and says why."""

    tag = "estimate_stiffness"
    params = (
        Param("step", float, 0.006, "1", (0.0005, 0.1),
              "first closure step per finger (steps shrink on stiff objects)"),
        Param("approach_step", float, 0.01, "1", (0.0005, 0.1),
              "closure step per finger until the force rises (visual contact comes before the load)"),
        Param("max_approach_mm", float, 20.0, "mm", (0.0, 100.0),
              "refuse when no force is felt within this compression after the visual contact"),
        Param("min_step", float, 0.0003, "1", (0.00001, 0.1), "smallest closure step"),
        Param("min_samples", int, 5, "1", (2, 100), "loaded samples wanted before the probe force is reached"),
        Param("settle_s", float, 0.1, "s", (0.0, 2.0), "wait after each step before sampling"),
        Param("max_steps", int, 40, "1", (2, 200), "most steps in one probe"),
        Param("probe_force_n", float, 1.5, "N", (0.05, 50.0), "stop the probe once a finger feels this force"),
        Param("max_deformation_mm", float, 4.0, "mm", (0.1, 50.0), "stop the probe at this total compression"),
        Param("max_strain", float, 0.08, "1", (0.005, 0.5), "stop the probe at this compression / width"),
        Param("deformation", str, "travel", doc="what measures the compression: finger travel, or the object's "
              "width from depth", choices=("travel", "width")),
        Param("travel_mm_per_closure", float, DEFAULT_TRAVEL_MM_PER_CLOSURE, "mm", (1.0, 1000.0),
              "fingertip travel per unit closure (a property of the hand)"),
        Param("min_r2", float, 0.85, "1", (0.0, 1.0), "refuse fits with a lower R^2"),
        Param("max_relative_stderr", float, 0.2, "1", (0.0, 10.0), "refuse fits whose slope is less certain"),
        Param("resolution_mm", float, 0.05, "mm", (0.0, 20.0), "smallest deformation the measurement resolves"),
        Param("soft_below_pa", float, 6.0e4, "Pa", (1.0, None), "moduli below this are soft"),
        Param("hard_from_pa", float, 1.0e6, "Pa", (1.0, None), "moduli from this on are hard"),
        Param("pad_width_mm", float, 20.0, "mm", (1.0, 200.0), "pad width across the closing plane"),
        Param("pad_length_mm", float, 40.0, "mm", (1.0, 200.0), "pad length along the finger (contact height cap)"),
        Param("nominal_size_mm", list[float], (50.0, 50.0, 40.0), "mm", (1.0, 1000.0),
              "object size [width, depth, height] used when the image cannot measure it"),
        Param("timeout_s", float, 5.0, "s", (0.1, 60.0), "fail when the probe has not finished by then"),
    )
    reads = (K.HAND_STATE, K.FORCE_N, K.CONTACT_CLOSURE)
    optional_reads = (K.OBJECT_OBS, K.CAMERA_FRAME, K.BACKGROUND)
    writes = (K.STIFFNESS,)
    uses = ("hand", "force", "camera")

    # lifecycle ---------------------------------------------------------------------------------
    def start(self) -> Status | None:
        cell = self.require_cell()
        if cell.force is None:
            return self.fail("this cell has no force source (force: in the cell config)")
        self.fingers = tuple(cell.hand.fingers)
        contact = self.read(K.CONTACT_CLOSURE) or {}
        present = closures(self.read(K.HAND_STATE), self.fingers)
        self.contact = {f: float(contact.get(f, present[f])) for f in self.fingers}
        self.target = dict(self.contact)
        self.geometry_source = "nominal"
        self.size_mm = self._measure_size()
        self.width0_mm = self._width_now()
        self.samples: list[tuple[float, float, float | None]] = []  # travel mm, force N, width mm
        self.steps = 0
        self.step = self.p.approach_step
        self.load_index: int | None = None
        self.step_t = self.now()
        self.stop_reason = ""
        self._sample()
        return None

    def poll(self) -> Status:
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"stiffness probe did not finish within {self.p.timeout_s:g} s")
        if self.now() - self.step_t + 1e-9 < self.p.settle_s:
            self.require_cell().hand.command(self.target)
            return Status.RUNNING
        travel, force, _ = self._sample()
        prev_force = self.samples[-2][1] if len(self.samples) >= 2 else force
        if self.load_index is None:
            if force > self.samples[0][1] + LOAD_RISE_N:
                self.load_index = max(0, len(self.samples) - 2)
                self.step = min(self.step, self.p.step)
                if force >= self.p.probe_force_n and self.step > self.p.min_step:
                    self.samples.pop()
                    self.target = {f: self.target[f] - self.last_increment for f in self.fingers}
                    self.step = max(self.p.min_step, min(self.step, self.last_increment) / 4.0)
                    self.load_index = None
                    return self._next_step()
            elif travel >= self.p.max_approach_mm:
                return self._refuse(f"no force felt within {travel:.1f} mm of closing after the visual contact")
            else:
                return self._advance()
        loaded = len(self.samples) - 1 - self.load_index
        if force >= self.p.probe_force_n and loaded < self.p.min_samples and self.step > self.p.min_step:
            # Overshot with too few samples (a stiff object): back to the last target, smaller steps.
            self.samples.pop()
            self.target = {f: self.target[f] - self.last_increment for f in self.fingers}
            self.step = max(self.p.min_step, min(self.step, self.last_increment) / 4.0)
            self.load_index = None  # the force falls back: find where it rises again
            return self._next_step()
        limit_strain_mm = self.p.max_strain * self.size_mm[0]
        squeezed = travel - self.samples[self.load_index][0]
        if force >= self.p.probe_force_n:
            self.stop_reason = f"probe force {force:.2f} N reached"
        elif squeezed >= min(self.p.max_deformation_mm, limit_strain_mm):
            self.stop_reason = f"probe deformation {squeezed:.2f} mm reached"
        elif self.steps >= self.p.max_steps:
            self.stop_reason = f"{self.steps} steps done"
        if self.stop_reason:
            return self._finish()
        rise = force - prev_force
        if rise > 0:
            # Keep enough samples before the probe force: shrink the step on a steep rise.
            wanted = self.p.probe_force_n / (self.p.min_samples + 1)
            self.step = max(self.p.min_step, min(self.step, self.step * wanted / rise))
        return self._advance()

    def _advance(self) -> Status:
        self.steps += 1
        self.last_increment = self.step
        self.target = {f: self.target[f] + self.step for f in self.fingers}
        return self._next_step()

    def _next_step(self) -> Status:
        self.require_cell().hand.command(self.target)
        self.step_t = self.now()
        return Status.RUNNING

    def cancel(self) -> None:
        hand = self.require_cell().hand
        hand.command(closures(self.read(K.HAND_STATE), tuple(hand.fingers)))

    # measurement -------------------------------------------------------------------------------
    def _sample(self) -> tuple[float, float, float | None]:
        state = self.read(K.HAND_STATE)
        present = closures(state, self.fingers)
        # Total compression: both fingers' travel since contact (each pad moves into the object).
        travel = sum(max(0.0, present[f] - self.contact[f]) for f in self.fingers) * self.p.travel_mm_per_closure
        forces = self.read(K.FORCE_N) or {}
        force = float(np.mean([float(forces.get(f, 0.0)) for f in self.fingers]))
        sample = (travel, force, self._width_now())
        self.samples.append(sample)
        return sample

    def _width_now(self) -> float | None:
        frame, obs = self.read(K.CAMERA_FRAME), self.read(K.OBJECT_OBS)
        if frame is None or obs is None:
            return None
        return object_width_mm(frame, obs)

    def _measure_size(self) -> tuple[float, float, float]:
        """Width (closing axis), depth and height in mm from the image and the background's depth."""
        w, d, h = (float(v) for v in self.p.nominal_size_mm)
        frame, obs = self.read(K.CAMERA_FRAME), self.read(K.OBJECT_OBS)
        if frame is None or obs is None:
            return (w, d, h)
        width = object_width_mm(frame, obs)
        x0, y0, x1, y1 = obs.roi
        depth = frame.depth[y0:y1, x0:x1][obs.mask > 0]
        depth = depth[depth > 0]
        if width is None or depth.size == 0:
            return (w, d, h)
        z_m = float(np.median(depth)) * frame.depth_scale_m
        rows = np.flatnonzero((obs.mask > 0).any(axis=1))
        d = float(rows.size) * z_m / frame.intrinsics.fy * 1000.0
        background = self.read(K.BACKGROUND)
        bg_depth_m = getattr(background, "depth_m", None)
        if bg_depth_m is not None:
            table = bg_depth_m[y0:y1, x0:x1][obs.mask > 0]
            table = table[table > 0]
            if table.size:
                # the camera looks down: the table's depth minus the object's top (a low quantile)
                top_m = float(np.quantile(depth, 0.05)) * frame.depth_scale_m
                h_mm = (float(np.median(table)) - top_m) * 1000.0
                if h_mm > 1.0:
                    h = h_mm
        self.geometry_source = "image"
        return (width, d, h)

    # result ------------------------------------------------------------------------------------
    def _finish(self) -> Status:
        travel = np.array([s[0] for s in self.samples])
        force = np.array([s[1] for s in self.samples])
        if self.p.deformation == "width":
            widths = [s[2] for s in self.samples]
            if self.width0_mm is None or any(wd is None for wd in widths):
                return self._refuse("the object's width from depth is not available for every sample")
            deformation = np.array([self.width0_mm - float(wd) for wd in widths])  # type: ignore[arg-type]
        else:
            deformation = travel
        # Samples before the pads load the object are dropped: the image shows contact first.
        keep = np.zeros(force.shape, dtype=bool)
        keep[self.load_index or 0:] = True
        criteria = S.FitCriteria(min_r2=self.p.min_r2, max_relative_stderr=self.p.max_relative_stderr,
                                 resolution_mm=self.p.resolution_mm)
        try:
            fit = S.fit_hooke(deformation[keep], force[keep])
            accepted = S.assess(fit, criteria)
        except S.PoorFit as e:
            return self._refuse(str(e))
        w, d, h = self.size_mm
        geometry = S.contact_geometry(w, d, h, self.p.pad_width_mm, self.p.pad_length_mm)
        modulus = S.effective_modulus_pa(accepted.stiffness_n_per_mm, geometry)
        try:
            bounds = S.ClassBounds(self.p.soft_below_pa, self.p.hard_from_pa)
        except ValueError as e:
            return self._refuse(str(e))
        klass = S.classify(modulus, bounds)
        result: dict[str, Any] = {
            "stiffness_n_per_mm": accepted.stiffness_n_per_mm, "bound": accepted.bound,
            "modulus_pa": modulus, "class": klass, "r2": fit.r2, "residual_n": fit.residual_rms_n,
            "stderr_n_per_mm": fit.stderr_n_per_mm if math.isfinite(fit.stderr_n_per_mm) else None,
            "confidence": accepted.confidence, "samples": int(keep.sum()),
            "width_mm": w, "depth_mm": d, "height_mm": h, "geometry": self.geometry_source,
            "mass_g": S.estimate_mass_g(w, d, h), "peak_force_n": float(force.max()),
            "deformation_mm": float(deformation.max()), "travel_mm_per_closure": self.p.travel_mm_per_closure,
            "stop": self.stop_reason, "refused": "",
        }
        self.write(K.STIFFNESS, result)
        rel = "at least " if accepted.bound else ""
        self.feedback_message = f"{klass}: k {rel}{accepted.stiffness_n_per_mm:.3g} N/mm, E ~ {modulus:.3g} Pa"
        self.emit("stiffness", self.feedback_message, stiffness_n_per_mm=round(accepted.stiffness_n_per_mm, 4),
                  modulus_pa=round(modulus), klass=klass, r2=round(fit.r2, 3),
                  confidence=round(accepted.confidence, 3), samples=int(keep.sum()))
        return Status.SUCCESS

    def _refuse(self, reason: str) -> Status:
        self.write(K.STIFFNESS, {"class": None, "refused": reason, "samples": len(self.samples)})
        return self.fail(f"stiffness not classified: {reason}")
