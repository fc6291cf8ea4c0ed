"""`estimate_stiffness`: a short exploratory squeeze after contact, then Hooke's law by least squares.

Method B's recognition on the two-finger cell: from the contact closure, both fingers close in
small steps; after each step settles, the force (the cell's force source) and the deformation
(the fingers' travel since contact, the object's width from depth, or the pads' gap in the image)
are recorded. The fit gives the stiffness k (N/mm), the contact geometry from the image gives an
effective Young's modulus E = k L / A, and the modulus gives a class. A poor fit is refused, with
the reason, and the behaviour fails so that a recipe can fall back (e.g. to the visual squeeze).
The probe's steps, fit and result are `vfgrasp_bt.core.stiffness_probe`; what it measures in the
image and depth is `vfgrasp_bt.core.probe_geometry`. Finger travel includes the hand's own
compliance, which the cell's hand calibration (`vfgrasp calibrate hand`) takes off.
"""

from __future__ import annotations

from py_trees.common import Status

from behaviours._common import closures
from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.calibration import hand_calibration_for, travel_mm_per_closure_for
from vfgrasp_bt.core.camera_mount import camera_in_hand_of
from vfgrasp_bt.core.probe_geometry import ItemDims, PadGapGauge, compression_width_mm, item_dims
from vfgrasp_bt.core.stiffness_probe import (
    MEASURES,
    HandCompliance,
    ProbeSettings,
    StiffnessEstimate,
    StiffnessProbe,
    hand_compliance,
)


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
              choices=MEASURES),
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

    def start(self) -> Status | None:
        cell = self.require_cell()
        if cell.force is None:
            return self.fail("this cell has no force source (force: in the cell config)")
        self.fingers = tuple(cell.hand.fingers)
        travel_mm, travel_from = travel_mm_per_closure_for(cell.config, self.p.travel_mm_per_closure)
        contact = self.read(K.CONTACT_CLOSURE) or {}
        present = closures(self.read(K.HAND_STATE), self.fingers)
        self.probe = StiffnessProbe(ProbeSettings.from_params(self.p.as_dict()),
                                    {f: float(contact.get(f, present[f])) for f in self.fingers},
                                    travel_mm, travel_from)
        self.gauge = PadGapGauge()
        self.item = self._measure_item()
        self.step_t = self.now()
        self._sample()
        return None

    def poll(self) -> Status:
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"stiffness probe did not finish within {self.p.timeout_s:g} s")
        if self.item.source == "nominal" and not self.probe.loading and self.read(K.OBJECT_OBS) is not None:
            # the first observation of a just-detected item comes a tick after the detection: measure
            # its size then, while the pads are still approaching it
            self.item = self._measure_item()
        hand = self.require_cell().hand
        if self.now() - self.step_t + 1e-9 < self.p.settle_s:
            hand.command(self.probe.target)
            return Status.RUNNING
        self._sample()
        step = self.probe.next_step(self.item.width_mm)
        if step.kind == "refuse":
            return self._report(self.probe.refusal(step.reason, self.item))
        if step.kind == "finish":
            return self._finish()
        hand.command(self.probe.target)
        self.step_t = self.now()
        return Status.RUNNING

    def cancel(self) -> None:
        hand = self.require_cell().hand
        hand.command(closures(self.read(K.HAND_STATE), tuple(hand.fingers)))

    def _sample(self) -> None:
        frame, obs = self.read(K.CAMERA_FRAME), self.read(K.OBJECT_OBS)
        width = compression_width_mm(self.p.deformation, frame, obs, self.gauge)
        gap = self.gauge.measure(frame, obs) if self.probe.s.checks_image else None
        self.probe.record(closures(self.read(K.HAND_STATE), self.fingers), self.read(K.FORCE_N) or {}, width, gap)

    def _measure_item(self) -> ItemDims:
        background = self.read(K.BACKGROUND)
        return item_dims(self.p.nominal_size_mm, self.read(K.ITEM_SIZE), self.read(K.CAMERA_FRAME),
                         self.read(K.OBJECT_OBS), getattr(background, "depth_m", None),
                         camera_in_hand_of(self.require_cell().config))

    def _hand(self) -> HandCompliance | None:
        """The hand's own stiffness: the parameter, else the cell's hand calibration."""
        given = self.p.hand_n_per_closure
        calibration = hand_calibration_for(self.require_cell().config) if given <= 0 else None
        return hand_compliance(given, self.p.hand_spread, calibration)

    def _finish(self) -> Status:
        fit = self.probe.assess(self.gauge.mm_per_px)
        if fit.overruled:
            self.emit("stiffness_image_check", f"{fit.overruled}; but the pads' gap at the contact closed by less "
                      f"than {self.p.image_check_px:g} px ({fit.check_mm:.2f} mm) while the force rose: the item "
                      f"is hard (the finger travel was it moving, not compressing)")
        return self._report(self.probe.estimate(fit, self.item, self._hand() if fit.corrects_hand else None))

    def _report(self, est: StiffnessEstimate) -> Status:
        self.write(K.STIFFNESS, est)
        curve = [list(row) for row in est.curve]
        if est.refused:
            self.emit("stiffness_refused", est.refused, curve=curve,
                      peak_pad_n=None if est.peak_pad_n is None else round(est.peak_pad_n, 4))
            return self.fail(f"stiffness not classified: {est.refused}")
        self.feedback_message = est.summary
        self.emit("stiffness", self.feedback_message, stiffness_n_per_mm=round(est.stiffness_n_per_mm, 4),
                  measured_n_per_mm=round(est.measured_n_per_mm, 4), bound=est.bound,
                  yield_force_n=None if est.yield_force_n is None else round(est.yield_force_n, 4),
                  modulus_pa=round(est.modulus_pa), modulus_model=est.modulus_model, klass=est.klass,
                  r2=round(est.r2, 3), confidence=round(est.confidence, 3), samples=est.samples,
                  travel_mm_per_closure=round(est.travel_mm_per_closure, 3), travel_from=est.travel_from,
                  curve=curve, offset_n=round(est.offset_n, 4), geometry=est.geometry,
                  size_mm=[round(v, 1) for v in (est.width_mm, est.depth_mm, est.height_mm)],
                  peak_pad_n=round(est.peak_pad_n, 4),
                  volume_mm3=None if est.volume_mm3 is None else round(est.volume_mm3))
        return Status.SUCCESS
