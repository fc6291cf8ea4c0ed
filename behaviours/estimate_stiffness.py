"""`estimate_stiffness`: a short exploratory squeeze after contact, then Hooke's law by least squares.

Method B's recognition on the two-finger cell: from the contact closure, both fingers close in
small steps; after each step settles, the force (the cell's force source) and the deformation
(the fingers' travel since contact, or the object's width from depth) are recorded. The fit gives
the stiffness k (N/mm), the contact geometry from the image gives an effective Young's modulus
E = k L / A, and the modulus gives a class. A poor fit is refused, with the reason, and the
behaviour fails so that a recipe can fall back (e.g. to the visual squeeze).

Finger travel measures the object and the fingers in series: an underactuated finger also moves
when it presses a rigid item (its links wrap, its joint springs give). The cell's hand calibration
(`vfgrasp calibrate hand`: the same probe on rigid items) gives that compliance, which is taken
off: 1/k_object = 1/k_measured - 1/k_hand. An object whose measured compliance is within the
calibration's spread of the hand's own is hard (k is then a lower bound).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from py_trees.common import Status

from behaviours._common import closures
from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core import stiffness as S
from vfgrasp_bt.core.calibration import DEFAULT_TRAVEL_MM_PER_CLOSURE, hand_calibration_for, travel_mm_per_closure_for
from vfgrasp_bt.core.camera_mount import camera_in_hand_of
from vfgrasp_bt.core.perception.geometry import object_width_mm
from vfgrasp_bt.core.perception.item_size import item_size
from vfgrasp_bt.core.perception.pads import contact_gap, contact_rows, measure_pad_gap

__all__ = ["DEFAULT_TRAVEL_MM_PER_CLOSURE", "EstimateStiffness"]  # the default lives in drivers.force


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
        Param("load_n", float, 0.2, "N", (0.0, 50.0),
              "mean pad force that marks the pads loading the object (samples below it are not fitted)"),
        Param("hand_n_per_closure", float, 0.0, "N", (0.0, 100000.0),
              "the hand's own stiffness: pad force per unit measured closure (both fingers) on a rigid "
              "item (0: the cell's hand calibration; without one, no series correction)"),
        Param("hand_spread", float, -1.0, "1", (-1.0, 10.0),
              "trust share of the hand's stiffness (-1: the calibration's spread)"),
        Param("min_samples", int, 5, "1", (2, 100), "loaded samples wanted before the probe force is reached"),
        Param("settle_s", float, 0.1, "s", (0.0, 2.0), "wait after each step before sampling"),
        Param("max_steps", int, 40, "1", (2, 200), "most steps in one probe"),
        Param("probe_force_n", float, 1.5, "N", (0.05, 50.0), "stop the probe once a finger feels this force"),
        Param("max_deformation_mm", float, 4.0, "mm", (0.1, 50.0), "stop the probe at this total compression"),
        Param("max_strain", float, 0.08, "1", (0.005, 0.5), "stop the probe at this compression / width"),
        Param("deformation", str, "travel", doc="what measures the compression: finger travel, the object's "
              "width from depth, or the gap between the pads in the image (sub-pixel inner edges)",
              choices=("travel", "width", "image")),
        Param("travel_mm_per_closure", float, 0.0, "mm", (0.0, 1000.0),
              "fingertip travel per unit closure (0: the cell's hand calibration, `vfgrasp calibrate hand`; "
              "without one a stated default)"),
        Param("image_check_px", float, 0.0, "px", (0.0, 20.0),
              "travel: when the fit is refused, also look at the pads' gap at the contact in the image; if it "
              "closed by less than this many pixels while the force rose, the item is hard and the travel was "
              "it moving (riding up between converging pads), not compression (0: no check)"),
        Param("min_r2", float, 0.85, "1", (0.0, 1.0), "refuse fits with a lower R^2"),
        Param("max_relative_stderr", float, 0.2, "1", (0.0, 10.0), "refuse fits whose slope is less certain"),
        Param("resolution_mm", float, 0.05, "mm", (0.0, 20.0), "smallest deformation the measurement resolves"),
        Param("soft_below_pa", float, 6.0e4, "Pa", (1.0, None), "moduli below this are soft"),
        Param("hard_from_pa", float, 1.0e6, "Pa", (1.0, None), "moduli from this on are hard"),
        Param("modulus_model", str, "block", doc="how k becomes a modulus: a block squeezed over its whole width "
              "(E = k L / A), or `punch`: L at most sqrt(pi A), the pads pressing like flat punches on an "
              "object much longer than their patch", choices=("block", "punch")),
        Param("pad_width_mm", float, 20.0, "mm", (1.0, 200.0), "pad width across the closing plane"),
        Param("pad_length_mm", float, 40.0, "mm", (1.0, 200.0), "pad length along the finger (contact height cap)"),
        Param("nominal_size_mm", list[float], (50.0, 50.0, 40.0), "mm", (1.0, 1000.0),
              "object size [width, depth, height] used when the image cannot measure it"),
        Param("timeout_s", float, 5.0, "s", (0.1, 60.0), "fail when the probe has not finished by then"),
    )
    reads = (K.HAND_STATE, K.FORCE_N)
    optional_reads = (K.CONTACT_CLOSURE, K.OBJECT_OBS, K.CAMERA_FRAME, K.BACKGROUND, K.ITEM_SIZE)
    writes = (K.STIFFNESS,)
    uses = ("hand", "force", "camera")

    # lifecycle ---------------------------------------------------------------------------------
    def start(self) -> Status | None:
        cell = self.require_cell()
        if cell.force is None:
            return self.fail("this cell has no force source (force: in the cell config)")
        self.fingers = tuple(cell.hand.fingers)
        self.travel_mm, self.travel_from = travel_mm_per_closure_for(cell.config, self.p.travel_mm_per_closure)
        contact = self.read(K.CONTACT_CLOSURE) or {}
        present = closures(self.read(K.HAND_STATE), self.fingers)
        self.contact = {f: float(contact.get(f, present[f])) for f in self.fingers}
        self.target = dict(self.contact)
        self.geometry_source = "nominal"
        self.pad_rows: tuple[int, int] | None = None
        self.mm_per_px: float | None = None
        self.size_mm = self._measure_size()
        self.samples: list[tuple[float, float, float | None]] = []  # travel mm, force N, width mm
        self.pad_max_n: list[float] = []  # per sample, kept in step with self.samples
        self.gaps: list[float | None] = []  # travel with image_check_mm: the pads' gap at the contact, mm
        self.steps = 0
        self.step = self.p.approach_step
        self.load_index: int | None = None
        self.step_t = self.now()
        self.stop_reason = ""
        self.last_increment = 0.0
        self.backoff = 0.0
        self.last_load = 0.0
        self.probe_limit_n = self.p.probe_force_n  # the mean pad force that ends the probe
        self._sample()
        return None

    def poll(self) -> Status:
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"stiffness probe did not finish within {self.p.timeout_s:g} s")
        if self.geometry_source == "nominal" and self.load_index is None and self.read(K.OBJECT_OBS) is not None:
            # the first observation of a just-detected item comes a tick after the detection: measure
            # its size then, while the pads are still approaching it
            self.size_mm = self._measure_size()
        if self.now() - self.step_t + 1e-9 < self.p.settle_s:
            self.require_cell().hand.command(self.target)
            return Status.RUNNING
        travel, force, _ = self._sample()
        load = self.last_load
        prev_force = self.samples[-2][1] if len(self.samples) >= 2 else force
        if self.load_index is None and self.steps == 0 and load >= self.p.load_n:
            # Contact left the pads already pressing: open until the force falls, then probe from there.
            if self.backoff >= self.p.max_approach_mm / self.travel_mm:
                return self._refuse(f"the force stays at {force:.2f} N after opening {self.backoff:.3f} closure")
            self.backoff += self.p.approach_step
            self.target = {f: self.target[f] - self.p.approach_step for f in self.fingers}
            # travel counts from where the probe starts again (below the visual contact, the
            # clamped travel would stay 0 while the force rises: a refused fit)
            self.contact = dict(self.target)
            self.samples.clear()
            self.pad_max_n.clear()
            return self._next_step()
        if self.load_index is None:
            if load >= self.p.load_n:
                # the image measures the gap between two loaded pads: from the first sample with
                # both loaded (before it one pad may only push the item across the table)
                back = 1 if self.p.deformation == "image" else 2
                self.load_index = max(0, len(self.samples) - back)
                if self.p.deformation == "image":
                    # the probe force counts between the two loaded pads: the share of the mean
                    # force that one pad alone carried before the other touched (an off-centre
                    # item wedged against the table) is not part of it (at most the probe force)
                    self.probe_limit_n = self.p.probe_force_n + min(self.p.probe_force_n, max(0.0, force - load))
                self.step = min(self.step, self.p.step)
                if force >= self.probe_limit_n and self.step > self.p.min_step:
                    self.samples.pop()
                    self.pad_max_n.pop()
                    self.target = {f: self.target[f] - self.last_increment for f in self.fingers}
                    self.step = max(self.p.min_step, min(self.step, self.last_increment) / 4.0)
                    self.load_index = None
                    return self._next_step()
            elif travel >= self.p.max_approach_mm:
                return self._refuse(f"no force felt within {travel:.1f} mm of closing after the visual contact")
            else:
                return self._advance()
        loaded = len(self.samples) - 1 - self.load_index
        if force >= self.probe_limit_n and loaded < self.p.min_samples and self.step > self.p.min_step:
            # Overshot with too few samples (a stiff object): back to the last target, smaller steps.
            self.samples.pop()
            self.pad_max_n.pop()
            self.target = {f: self.target[f] - self.last_increment for f in self.fingers}
            self.step = max(self.p.min_step, min(self.step, self.last_increment) / 4.0)
            self.load_index = None  # the force falls back: find where it rises again
            return self._next_step()
        limit_strain_mm = self.p.max_strain * self.size_mm[0]
        squeezed = travel - self.samples[self.load_index][0]
        if force >= self.probe_limit_n:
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
        travel = sum(max(0.0, present[f] - self.contact[f]) for f in self.fingers) * self.travel_mm
        forces = self.read(K.FORCE_N) or {}
        per_finger = [float(forces.get(f, 0.0)) for f in self.fingers]
        force = float(np.mean(per_finger))
        # each sample's larger pad reading: an item between two pads presses both alike, and a finger
        # touching it off its sensing pad reads low (what a servo acting on the larger reading compares)
        self.pad_max_n.append(max(per_finger, default=0.0))
        # what marks the pads loading the object: the mean pad force, or for the image (a gap
        # between two pads pressing the item) the least loaded pad's
        self.last_load = min(per_finger) if self.p.deformation == "image" else force
        sample = (travel, force, self._width_now())
        self.samples.append(sample)
        if self.p.image_check_px > 0 and self.p.deformation == "travel":
            self.gaps.append(self._pad_gap_mm(self.read(K.CAMERA_FRAME), self.read(K.OBJECT_OBS)))
        return sample

    def _width_now(self) -> float | None:
        frame, obs = self.read(K.CAMERA_FRAME), self.read(K.OBJECT_OBS)
        if self.p.deformation == "image":
            return self._pad_gap_mm(frame, obs)
        if frame is None or obs is None:
            return None
        return object_width_mm(frame, obs)

    def _pad_gap_mm(self, frame: Any, obs: Any) -> float | None:
        """The pads' gap in the image with the mm scale of the first frame measured. With the
        item seen: at each pad's contact band, found again in every frame (a pad that tilts about
        its contact or an item that rides up between the converging pads moves the contact off
        fixed rows). Without it: over the rows of the first frame (the fingertips)."""
        if frame is None:
            return None
        split = float(obs.centroid_px[0]) if obs is not None else float(frame.intrinsics.ppx)
        if obs is not None:
            at_contact = contact_gap(frame, obs.full_mask(frame.color_bgr.shape), split)
            if at_contact is None:
                return None
            if self.mm_per_px is None:
                if at_contact.mm_per_px is None:
                    return None
                self.mm_per_px = at_contact.mm_per_px
            return at_contact.gap_px * self.mm_per_px
        if self.pad_rows is None:
            mask = obs.full_mask(frame.color_bgr.shape) if obs is not None else None
            self.pad_rows = contact_rows(frame.color_bgr, mask, split)
            if self.pad_rows is None:
                return None
        gap = measure_pad_gap(frame, split, self.pad_rows)
        if gap is None:
            return None
        if self.mm_per_px is None:
            if gap.mm_per_px is None:
                return None
            self.mm_per_px = gap.mm_per_px
        return gap.gap_px * self.mm_per_px

    def _measure_size(self) -> tuple[float, float, float]:
        """Width (closing axis), depth and height in mm from the image and the background's depth;
        also the item's volume (mm^3) from its height map when the background depth is known."""
        w, d, h = (float(v) for v in self.p.nominal_size_mm)
        self.volume_mm3: float | None = None
        measured = self.read(K.ITEM_SIZE)
        if measured is not None:
            # measured by `approach` before the hand moved (the background no longer matches the view)
            self.volume_mm3 = measured.volume_mm3
            self.geometry_source = "hand frame"
            return (measured.width_mm, measured.depth_mm, measured.height_mm)
        frame, obs = self.read(K.CAMERA_FRAME), self.read(K.OBJECT_OBS)
        if frame is None or obs is None:
            return (w, d, h)
        background = self.read(K.BACKGROUND)
        bg_depth_m = getattr(background, "depth_m", None)
        mount = camera_in_hand_of(self.require_cell().config)
        if mount is not None and bg_depth_m is not None:
            # the camera's mount known: measure in the hand frame (depth along an oblique optical
            # axis is not height)
            size = item_size(frame, obs.mask, obs.roi, bg_depth_m, mount)
            if size is not None and size.height_mm > 1.0:
                self.volume_mm3 = size.volume_mm3
                self.geometry_source = "hand frame"
                return (size.width_mm, size.depth_mm, size.height_mm)
        width = object_width_mm(frame, obs)
        x0, y0, x1, y1 = obs.roi
        inside = obs.mask > 0
        depth_all = frame.depth[y0:y1, x0:x1].astype(float) * frame.depth_scale_m
        depth = depth_all[inside]
        depth = depth[depth > 0]
        if width is None or depth.size == 0:
            return (w, d, h)
        z_m = float(np.median(depth))
        rows = np.flatnonzero(inside.any(axis=1))
        d = float(rows.size) * z_m / frame.intrinsics.fy * 1000.0
        if bg_depth_m is not None:
            bg = np.asarray(bg_depth_m, dtype=float)[y0:y1, x0:x1]
            table = bg[inside]
            table = table[table > 0]
            if table.size:
                # the camera looks down: the table's depth minus the object's top (a low quantile)
                h_mm = (float(np.median(table)) - float(np.quantile(depth, 0.05))) * 1000.0
                if h_mm > 1.0:
                    h = h_mm
                valid = inside & (depth_all > 0) & (bg > 0)
                z = depth_all[valid]
                heights = (bg[valid] - z) * 1000.0
                area = (z * 1000.0 / frame.intrinsics.fx) * (z * 1000.0 / frame.intrinsics.fy)
                # pixels hidden by the fingers count at the median height of the visible ones
                seen = S.volume_mm3(heights, area)
                share = max(float(valid.sum()) / max(1.0, float(inside.sum())), 0.5)
                self.volume_mm3 = seen / share
        self.geometry_source = "image"
        return (width, d, h)

    # result ------------------------------------------------------------------------------------
    def _finish(self) -> Status:
        force = np.array([s[1] for s in self.samples])
        deformation = self._deformation()
        # Samples before the pads load the object are dropped: the image shows contact first.
        keep = np.zeros(force.shape, dtype=bool)
        keep[self.load_index or 0:] = True
        if not np.all(np.isfinite(deformation[keep])):
            what = ("the pads' gap in the image" if self.p.deformation == "image"
                    else "the object's width from depth")
            return self._refuse(f"{what} is not available for every loaded sample")
        criteria = S.FitCriteria(min_r2=self.p.min_r2, max_relative_stderr=self.p.max_relative_stderr,
                                 resolution_mm=self.p.resolution_mm)
        try:
            if self.p.deformation == "image":
                # a compression at the contact: a gap that grows while the force rises is no
                # compression either (an item riding up between the converging pads)
                accepted = S.assess_compression(deformation[keep], force[keep], criteria)
                fit = accepted.fit
            else:
                fit = S.fit_hooke(deformation[keep], force[keep])
                accepted = S.assess(fit, criteria)
        except S.PoorFit as e:
            checked = self._image_check(force, keep)
            if checked is None:
                return self._refuse(str(e), keep)
            accepted, fit = checked, checked.fit
            self.emit("stiffness_image_check", f"{e}; but the pads' gap at the contact closed by less than "
                      f"{self.p.image_check_px:g} px ({self.image_check_mm:.2f} mm) while the force rose: the item "
                      f"is hard (the finger travel was it moving, not compressing)")
        w, d, h = self.size_mm
        measured_k = accepted.stiffness_n_per_mm
        k, bound, hand_k = measured_k, accepted.bound, None
        if self.p.deformation == "travel" and not accepted.bound:
            hand_k, spread = self._hand()
            if hand_k is not None:
                corrected = S.remove_hand_compliance(measured_k, hand_k, spread)
                k, bound = corrected.stiffness_n_per_mm, corrected.bound
        geometry = S.contact_geometry(w, d, h, self.p.pad_width_mm, self.p.pad_length_mm)
        modulus = S.effective_modulus_pa(k, geometry, self.p.modulus_model)
        try:
            bounds = S.ClassBounds(self.p.soft_below_pa, self.p.hard_from_pa)
        except ValueError as e:
            return self._refuse(str(e))
        # a lower bound means the item is indistinguishable from rigid for this measurement, whatever
        # modulus the bound converts to (a hand-limited bound can sit in the soft band)
        klass = "hard" if bound else S.classify(modulus, bounds)
        result: dict[str, Any] = {
            "stiffness_n_per_mm": k, "bound": bound, "measured_n_per_mm": measured_k,
            "hand_n_per_mm": hand_k, "yield_force_n": accepted.yield_force_n,
            "modulus_pa": modulus, "modulus_model": self.p.modulus_model, "class": klass, "r2": fit.r2,
            "residual_n": fit.residual_rms_n,
            "stderr_n_per_mm": fit.stderr_n_per_mm if math.isfinite(fit.stderr_n_per_mm) else None,
            "confidence": accepted.confidence, "samples": int(keep.sum()),
            "width_mm": w, "depth_mm": d, "height_mm": h, "geometry": self.geometry_source,
            "volume_mm3": self.volume_mm3,
            "mass_g": (self.volume_mm3 / 1000.0 if self.volume_mm3 else S.estimate_mass_g(w, d, h)),
            "peak_force_n": float(force.max()), "peak_pad_n": max(self.pad_max_n),
            "deformation_mm": float(deformation[keep].max() - deformation[keep][0]),
            "travel_mm_per_closure": self.travel_mm, "travel_from": self.travel_from,
            "stop": self.stop_reason, "refused": "",
            "curve": self._curve(deformation, force, keep),
        }
        self.write(K.STIFFNESS, result)
        rel = "at least " if bound else ""
        gave = "" if accepted.yield_force_n is None else f", moved in the grip from {accepted.yield_force_n:.2f} N"
        self.feedback_message = f"{klass}: k {rel}{k:.3g} N/mm, E ~ {modulus:.3g} Pa{gave}"
        self.emit("stiffness", self.feedback_message, stiffness_n_per_mm=round(k, 4),
                  measured_n_per_mm=round(measured_k, 4), bound=bound,
                  yield_force_n=None if accepted.yield_force_n is None else round(accepted.yield_force_n, 4),
                  modulus_pa=round(modulus), modulus_model=self.p.modulus_model, klass=klass, r2=round(fit.r2, 3),
                  confidence=round(accepted.confidence, 3), samples=int(keep.sum()),
                  travel_mm_per_closure=round(self.travel_mm, 3), travel_from=self.travel_from,
                  curve=result["curve"], offset_n=round(fit.offset_n, 4), geometry=self.geometry_source,
                  size_mm=[round(v, 1) for v in self.size_mm], peak_pad_n=round(result["peak_pad_n"], 4),
                  volume_mm3=None if self.volume_mm3 is None else round(self.volume_mm3))
        return Status.SUCCESS

    def _image_check(self, force: np.ndarray, keep: np.ndarray) -> S.StiffnessAssessment | None:
        """A refused travel fit, checked in the image: hard when the pads' gap at the contact never
        closed by `image_check_px` pixels over the loaded samples while the force rose (None: not
        hard, or not measured in every loaded sample)."""
        if self.p.image_check_px <= 0 or len(self.gaps) != len(self.samples) or not self.mm_per_px:
            return None
        self.image_check_mm = self.p.image_check_px * self.mm_per_px
        gaps = np.array([np.nan if g is None else float(g) for g in self.gaps])[keep]
        if gaps.size < 2 or not np.all(np.isfinite(gaps)):
            return None
        criteria = S.FitCriteria(min_r2=self.p.min_r2, max_relative_stderr=self.p.max_relative_stderr,
                                 resolution_mm=self.image_check_mm)
        try:
            checked = S.assess_compression(gaps[0] - gaps, force[keep], criteria)
        except S.PoorFit:
            return None
        if not checked.bound:
            return None
        # the fingers began to travel (the item to move) at this force: holding harder moves it on
        travel = np.array([smp[0] for smp in self.samples])[keep]
        moved = np.nonzero(travel - travel[0] >= self.p.resolution_mm)[0]
        gave = float(force[keep][moved[0]]) if moved.size else None
        return dataclasses.replace(checked, yield_force_n=gave)

    def _deformation(self) -> np.ndarray:
        """Each sample's compression in mm by the chosen measure, from the first measured width
        (NaN where the image did not measure it)."""
        if self.p.deformation == "travel":
            return np.array([s[0] for s in self.samples])
        widths = np.array([np.nan if s[2] is None else float(s[2]) for s in self.samples])
        first = widths[np.isfinite(widths)]
        return (first[0] - widths) if first.size else widths

    @staticmethod
    def _curve(deformation: np.ndarray, force: np.ndarray, keep: np.ndarray) -> list[list[float]]:
        """The probe's samples as [deformation mm, force N, fitted 0/1] rows (for the plot and the record)."""
        rows = zip(deformation, force, keep, strict=True)
        return [[round(float(d), 4), round(float(f), 4), int(k)] for d, f, k in rows]

    def _hand(self) -> tuple[float | None, float]:
        """The hand's own stiffness in N/mm of summed travel, and its trusted spread."""
        spread = self.p.hand_spread
        if self.p.hand_n_per_closure > 0:
            return self.p.hand_n_per_closure / self.travel_mm, max(0.0, spread)
        cal = hand_calibration_for(self.require_cell().config)
        if cal is None or cal.hand_n_per_closure <= 0:
            return None, 0.0
        return cal.hand_n_per_closure / self.travel_mm, cal.spread if spread < 0 else spread

    def _refuse(self, reason: str, keep: np.ndarray | None = None) -> Status:
        w, d, h = self.size_mm
        volume = getattr(self, "volume_mm3", None)
        if self.samples:
            deformation = self._deformation()
            measured = np.isfinite(deformation)
            fitted = keep if keep is not None else np.zeros(len(self.samples), dtype=bool)
            curve = self._curve(deformation[measured], np.array([s[1] for s in self.samples])[measured],
                                fitted[measured])
        else:
            curve = []
        # the largest single-pad reading over the kept samples (None before any force)
        peak = max(getattr(self, "pad_max_n", None) or [0.0]) or None
        self.write(K.STIFFNESS, {"class": None, "refused": reason, "samples": len(self.samples), "curve": curve,
                                 "peak_pad_n": peak,
                                 "width_mm": w, "depth_mm": d, "height_mm": h, "volume_mm3": volume,
                                 "mass_g": volume / 1000.0 if volume else S.estimate_mass_g(w, d, h)})
        self.emit("stiffness_refused", reason, curve=curve, peak_pad_n=None if peak is None else round(peak, 4))
        return self.fail(f"stiffness not classified: {reason}")
