"""The stiffness probe (`estimate_stiffness`): its steps, its fit and its result. Pure.

`StiffnessProbe` is the exploratory squeeze as a small state machine. From the contact closure
both fingers close in steps; after each settled sample (the fingers' travel since contact, the
mean pad force, the compression the image or depth measured) it says what comes next: open
first when the pads already press at contact, step back with smaller steps when the force
overshoots before enough loaded samples, step on, finish at the force, deformation or step
limit, or refuse. `assess` fits Hooke's law to the loaded samples and `estimate` turns the fit
and the item's size into a `StiffnessEstimate`: k with the hand's compliance taken off, an
effective modulus and a class, or the refusal and its reason.

Finger travel measures the object and the fingers in series: an underactuated finger also moves
when it presses a rigid item (its links wrap, its joint springs give). The hand's own stiffness
(`HandCompliance`, from `vfgrasp calibrate hand`) is taken off: 1/k_object = 1/k_measured -
1/k_hand; an object whose measured compliance is within the calibration's spread of the hand's
own is hard (k is then a lower bound).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from vfgrasp_bt.core import stiffness as S
from vfgrasp_bt.core.calibration import HandCalibration
from vfgrasp_bt.core.params import FromParams
from vfgrasp_bt.core.probe_geometry import ItemDims
from vfgrasp_bt.core.types import PerFinger

MEASURES = ("travel", "width", "image")
"""What measures the compression: finger travel, the item's width from depth, the pads' gap in the image."""


@dataclass(frozen=True)
class StiffnessEstimate:
    """What a stiffness probe found (`/object/stiffness`): an accepted estimate (k, its class and the
    fit) or a refusal (`refused` says why, the fit's fields are None). Both carry the item's size and
    mass and the probe's curve, rows of (deformation mm, mean pad force N, fitted 0/1)."""

    width_mm: float
    depth_mm: float
    height_mm: float
    mass_g: float
    volume_mm3: float | None = None
    geometry: str = "nominal"            # where the size came from: nominal, image or hand frame
    refused: str = ""
    samples: int = 0
    curve: tuple[tuple[float, float, int], ...] = ()
    peak_pad_n: float | None = None      # the largest single-pad reading (None before any force)
    stiffness_n_per_mm: float | None = None
    bound: bool = False                  # k is a lower bound: the item is indistinguishable from rigid
    measured_n_per_mm: float | None = None
    hand_n_per_mm: float | None = None
    yield_force_n: float | None = None   # the force at which the item began to move in the grip
    modulus_pa: float | None = None
    modulus_model: str = ""
    klass: str | None = None
    r2: float | None = None
    residual_n: float | None = None
    stderr_n_per_mm: float | None = None
    offset_n: float | None = None
    confidence: float | None = None
    peak_force_n: float | None = None
    deformation_mm: float | None = None
    travel_mm_per_closure: float | None = None
    travel_from: str = ""
    stop: str = ""
    gap_closed_mm: float | None = None   # a refused probe: how far the pads' gap at the contact closed in
                                         # the image (the item's own compression; None: not measured)

    @property
    def accepted(self) -> bool:
        return not self.refused

    @property
    def summary(self) -> str:
        """One line for the feedback and the record: class, k, modulus, yield force."""
        rel = "at least " if self.bound else ""
        gave = "" if self.yield_force_n is None else f", moved in the grip from {self.yield_force_n:.2f} N"
        return f"{self.klass}: k {rel}{self.stiffness_n_per_mm:.3g} N/mm, E ~ {self.modulus_pa:.3g} Pa{gave}"


@dataclass(frozen=True)
class HandCompliance:
    """The hand's own stiffness in series with the item: pad force per unit measured closure summed
    over both fingers (`HandCalibration.hand_n_per_closure`) and the share of it to trust."""

    n_per_closure: float
    spread: float


def hand_compliance(given_n_per_closure: float, given_spread: float,
                    calibration: HandCalibration | None) -> HandCompliance | None:
    """A positive `given_n_per_closure` (its spread `given_spread`, at least 0), else the calibration's
    (its spread unless `given_spread` is 0 or more); None without either: no series correction."""
    if given_n_per_closure > 0:
        return HandCompliance(given_n_per_closure, max(0.0, given_spread))
    if calibration is None or calibration.hand_n_per_closure <= 0:
        return None
    return HandCompliance(calibration.hand_n_per_closure,
                          calibration.spread if given_spread < 0 else given_spread)


@dataclass(frozen=True)
class ProbeSettings(FromParams):
    """The probe's steps, limits, fit criteria and class bounds (`estimate_stiffness`'s parameters)."""

    step: float
    approach_step: float
    max_approach_mm: float
    min_step: float
    load_n: float
    min_samples: int
    max_steps: int
    probe_force_n: float
    max_deformation_mm: float
    max_strain: float
    deformation: str
    image_check_px: float
    min_r2: float
    max_relative_stderr: float
    resolution_mm: float
    soft_below_pa: float
    hard_from_pa: float
    modulus_model: str
    pad_width_mm: float
    pad_length_mm: float


    @property
    def checks_image(self) -> bool:
        """Travel probes with an image check also record the pads' gap at the contact."""
        return self.image_check_px > 0 and self.deformation == "travel"


@dataclass(frozen=True)
class ProbeSample:
    travel_mm: float            # both fingers' travel since contact: the total compression
    force_n: float              # the mean pad force
    width_mm: float | None      # the compression measure's width (image or depth; None: not measured)
    pad_max_n: float            # the larger pad reading


@dataclass(frozen=True)
class ProbeStep:
    """What the probe does after a sample: `step` (command `target`), `finish` or `refuse` (with the reason)."""

    kind: str
    reason: str = ""


STEP = ProbeStep("step")


@dataclass(frozen=True)
class ProbeFit:
    """The loaded samples' fit: accepted, or refused with the reason. `overruled` is the fit's
    refusal that the image check overruled ('' when none), `check_mm` that check's resolution."""

    deformation: np.ndarray
    force: np.ndarray
    keep: np.ndarray | None
    accepted: S.StiffnessAssessment | None = None
    refused: str = ""
    overruled: str = ""
    check_mm: float = 0.0
    corrects_hand: bool = False   # a travel measure of a deformable item: the hand's compliance comes off


def curve_rows(deformation: np.ndarray, force: np.ndarray, keep: np.ndarray) -> tuple[tuple[float, float, int], ...]:
    """The probe's samples as (deformation mm, force N, fitted 0/1) rows, for the plot and the record."""
    rows = zip(deformation, force, keep, strict=True)
    return tuple((round(float(d), 4), round(float(f), 4), int(k)) for d, f, k in rows)


class StiffnessProbe:
    """The probe's state: the closure target per finger, the samples, the step and where the load began."""

    def __init__(self, settings: ProbeSettings, contact: Mapping[str, float], travel_mm: float, travel_from: str):
        self.s = settings
        self.fingers = tuple(contact)
        self.travel_mm = travel_mm
        self.travel_from = travel_from
        self.contact = {f: float(v) for f, v in contact.items()}
        self._target = dict(self.contact)
        self.samples: list[ProbeSample] = []
        # the pads' gap at the contact per sample while `checks_image`; the check applies only when
        # every kept sample has one (the list is not shortened with the samples)
        self.gaps: list[float | None] = []
        self.steps = 0
        self.step = settings.approach_step
        self.load_index: int | None = None
        self.stop_reason = ""
        self.last_increment = 0.0
        self.backoff = 0.0
        self.last_load = 0.0
        self.probe_limit_n = settings.probe_force_n  # the mean pad force that ends the probe

    @property
    def target(self) -> PerFinger:
        return PerFinger(self._target)

    @property
    def loading(self) -> bool:
        """The pads have begun to load the item (the samples from `load_index` on are fitted)."""
        return self.load_index is not None

    def record(self, present: Mapping[str, float], forces: Mapping[str, float], width_mm: float | None,
               gap_mm: float | None = None) -> ProbeSample:
        """Add a sample from the fingers' closures, the pad forces and the compression measure."""
        travel = sum(max(0.0, present[f] - self.contact[f]) for f in self.fingers) * self.travel_mm
        per_finger = [float(forces.get(f, 0.0)) for f in self.fingers]
        force = float(np.mean(per_finger))
        # what marks the pads loading the object: the mean pad force, or for the image (a gap
        # between two pads pressing the item) the least loaded pad's
        self.last_load = min(per_finger) if self.s.deformation == "image" else force
        # the larger pad reading: an item between two pads presses both alike, and a finger touching
        # it off its sensing pad reads low (what a servo acting on the larger reading compares)
        sample = ProbeSample(travel, force, width_mm, max(per_finger, default=0.0))
        self.samples.append(sample)
        if self.s.checks_image:
            self.gaps.append(gap_mm)
        return sample

    def next_step(self, item_width_mm: float) -> ProbeStep:
        """Decide after the latest sample; `item_width_mm` sizes the strain limit."""
        s = self.s
        sample = self.samples[-1]
        travel, force, load = sample.travel_mm, sample.force_n, self.last_load
        prev_force = self.samples[-2].force_n if len(self.samples) >= 2 else force
        if self.load_index is None and self.steps == 0 and load >= s.load_n:
            # the pads press already at contact: open until the force falls, then probe from there
            if self.backoff >= s.max_approach_mm / self.travel_mm:
                return ProbeStep("refuse", f"the force stays at {force:.2f} N after opening {self.backoff:.3f} closure")
            self.backoff += s.approach_step
            self._target = {f: self._target[f] - s.approach_step for f in self.fingers}
            # travel counts from where the probe starts again (below the visual contact, the
            # clamped travel would stay 0 while the force rises: a refused fit)
            self.contact = dict(self._target)
            self.samples.clear()
            return STEP
        if self.load_index is None:
            if load >= s.load_n:
                # the image measures the gap between two loaded pads: from the first sample with
                # both loaded (before it one pad may only push the item across the table)
                back = 1 if s.deformation == "image" else 2
                self.load_index = max(0, len(self.samples) - back)
                if s.deformation == "image":
                    # the probe force counts between the two loaded pads: the share of the mean
                    # force that one pad alone carried before the other touched (an off-centre
                    # item wedged against the table) is not part of it (at most the probe force)
                    self.probe_limit_n = s.probe_force_n + min(s.probe_force_n, max(0.0, force - load))
                self.step = min(self.step, s.step)
                if force >= self.probe_limit_n and self.step > s.min_step:
                    return self._retreat()
            elif travel >= s.max_approach_mm:
                return ProbeStep("refuse", f"no force felt within {travel:.1f} mm of closing after the visual contact")
            else:
                return self._advance()
        loaded = len(self.samples) - 1 - self.load_index
        if force >= self.probe_limit_n and loaded < s.min_samples and self.step > s.min_step:
            # overshot with too few samples (a stiff object): back to the last target, smaller steps
            return self._retreat()
        limit_strain_mm = s.max_strain * item_width_mm
        squeezed = travel - self.samples[self.load_index].travel_mm
        if force >= self.probe_limit_n:
            self.stop_reason = f"probe force {force:.2f} N reached"
        elif squeezed >= min(s.max_deformation_mm, limit_strain_mm):
            self.stop_reason = f"probe deformation {squeezed:.2f} mm reached"
        elif self.steps >= s.max_steps:
            self.stop_reason = f"{self.steps} steps done"
        if self.stop_reason:
            return ProbeStep("finish", self.stop_reason)
        rise = force - prev_force
        if rise > 0:
            # keep enough samples before the probe force: shrink the step on a steep rise
            wanted = s.probe_force_n / (s.min_samples + 1)
            self.step = max(s.min_step, min(self.step, self.step * wanted / rise))
        return self._advance()

    def _advance(self) -> ProbeStep:
        self.steps += 1
        self.last_increment = self.step
        self._target = {f: self._target[f] + self.step for f in self.fingers}
        return STEP

    def _retreat(self) -> ProbeStep:
        """Drop the latest sample, go back to the last target, take smaller steps; the force falls
        back, so where it rises is found again."""
        self.samples.pop()
        self._target = {f: self._target[f] - self.last_increment for f in self.fingers}
        self.step = max(self.s.min_step, min(self.step, self.last_increment) / 4.0)
        self.load_index = None
        return STEP

    # result -----------------------------------------------------------------------------------
    def deformation(self) -> np.ndarray:
        """Each sample's compression in mm by the chosen measure, from the first measured width
        (NaN where it was not measured)."""
        if self.s.deformation == "travel":
            return np.array([smp.travel_mm for smp in self.samples])
        widths = np.array([np.nan if smp.width_mm is None else float(smp.width_mm) for smp in self.samples])
        first = widths[np.isfinite(widths)]
        return (first[0] - widths) if first.size else widths

    def assess(self, mm_per_px: float | None = None) -> ProbeFit:
        """Fit the samples from where the pads loaded the item; a refused travel fit is checked in
        the image (`mm_per_px`: the pads' gap scale) when the probe recorded the gaps."""
        s = self.s
        force = np.array([smp.force_n for smp in self.samples])
        deformation = self.deformation()
        # samples before the pads load the object are dropped: the image shows contact first
        keep = np.zeros(force.shape, dtype=bool)
        keep[self.load_index or 0:] = True
        if not np.all(np.isfinite(deformation[keep])):
            what = "the pads' gap in the image" if s.deformation == "image" else "the object's width from depth"
            return ProbeFit(deformation, force, None, refused=f"{what} is not available for every loaded sample")
        criteria = S.FitCriteria(min_r2=s.min_r2, max_relative_stderr=s.max_relative_stderr,
                                 resolution_mm=s.resolution_mm)
        overruled, check_mm = "", 0.0
        try:
            if s.deformation == "image":
                # a compression at the contact: a gap that grows while the force rises is no
                # compression either (an item riding up between the converging pads)
                accepted = S.assess_compression(deformation[keep], force[keep], criteria)
            else:
                accepted = S.assess(S.fit_hooke(deformation[keep], force[keep]), criteria)
        except S.PoorFit as e:
            check_mm = s.image_check_px * mm_per_px if mm_per_px else 0.0
            checked = self._image_check(force, keep, check_mm)
            if checked is None:
                return ProbeFit(deformation, force, keep, refused=str(e))
            accepted, overruled = checked, str(e)
        return ProbeFit(deformation, force, keep, accepted, overruled=overruled, check_mm=check_mm,
                        corrects_hand=s.deformation == "travel" and not accepted.bound)

    def _image_check(self, force: np.ndarray, keep: np.ndarray, check_mm: float) -> S.StiffnessAssessment | None:
        """A refused travel fit, checked in the image: hard when the pads' gap at the contact never
        closed by `check_mm` over the loaded samples while the force rose (None: not hard, or not
        measured in every loaded sample)."""
        if self.s.image_check_px <= 0 or len(self.gaps) != len(self.samples) or not check_mm:
            return None
        gaps = np.array([np.nan if g is None else float(g) for g in self.gaps])[keep]
        if gaps.size < 2 or not np.all(np.isfinite(gaps)):
            return None
        criteria = S.FitCriteria(min_r2=self.s.min_r2, max_relative_stderr=self.s.max_relative_stderr,
                                 resolution_mm=check_mm)
        try:
            checked = S.assess_compression(gaps[0] - gaps, force[keep], criteria)
        except S.PoorFit:
            return None
        if not checked.bound:
            return None
        # the fingers began to travel (the item to move) at this force: holding harder moves it on
        travel = np.array([smp.travel_mm for smp in self.samples])[keep]
        moved = np.nonzero(travel - travel[0] >= self.s.resolution_mm)[0]
        gave = float(force[keep][moved[0]]) if moved.size else None
        return dataclasses.replace(checked, yield_force_n=gave)

    def estimate(self, fit: ProbeFit, item: ItemDims, hand: HandCompliance | None = None) -> StiffnessEstimate:
        """The accepted fit as k (the hand's compliance taken off when `fit.corrects_hand`), a
        modulus from the contact geometry and a class; a refused fit as its refusal."""
        s = self.s
        if fit.accepted is None or fit.keep is None:
            return self.refusal(fit.refused, item, fit.keep)
        accepted, keep = fit.accepted, fit.keep
        w, d, h = item.width_mm, item.depth_mm, item.height_mm
        measured_k = accepted.stiffness_n_per_mm
        k, bound, hand_k = measured_k, accepted.bound, None
        if fit.corrects_hand and hand is not None:
            hand_k = hand.n_per_closure / self.travel_mm
            corrected = S.remove_hand_compliance(measured_k, hand_k, hand.spread)
            k, bound = corrected.stiffness_n_per_mm, corrected.bound
        geometry = S.contact_geometry(w, d, h, s.pad_width_mm, s.pad_length_mm)
        modulus = S.effective_modulus_pa(k, geometry, s.modulus_model)
        try:
            bounds = S.ClassBounds(s.soft_below_pa, s.hard_from_pa)
        except ValueError as e:
            return self.refusal(str(e), item)
        # a lower bound means the item is indistinguishable from rigid for this measurement, whatever
        # modulus the bound converts to (a hand-limited bound can sit in the soft band)
        klass = "hard" if bound else S.classify(modulus, bounds)
        f = accepted.fit
        loaded = fit.deformation[keep]
        return StiffnessEstimate(
            width_mm=w, depth_mm=d, height_mm=h, mass_g=item.mass_g, volume_mm3=item.volume_mm3,
            geometry=item.source, refused="", samples=int(keep.sum()),
            curve=curve_rows(fit.deformation, fit.force, keep), peak_pad_n=max(smp.pad_max_n for smp in self.samples),
            stiffness_n_per_mm=k, bound=bound, measured_n_per_mm=measured_k, hand_n_per_mm=hand_k,
            yield_force_n=accepted.yield_force_n, modulus_pa=modulus, modulus_model=s.modulus_model, klass=klass,
            r2=f.r2, residual_n=f.residual_rms_n,
            stderr_n_per_mm=f.stderr_n_per_mm if math.isfinite(f.stderr_n_per_mm) else None, offset_n=f.offset_n,
            confidence=accepted.confidence, peak_force_n=float(fit.force.max()),
            deformation_mm=float(loaded.max() - loaded[0]), travel_mm_per_closure=self.travel_mm,
            travel_from=self.travel_from, stop=self.stop_reason)

    def refusal(self, reason: str, item: ItemDims, keep: np.ndarray | None = None) -> StiffnessEstimate:
        """A refused probe's record: the reason, the measured samples (`keep`: those the refused fit
        used) and the item's size, which a force servo can still hold by."""
        if self.samples:
            deformation = self.deformation()
            measured = np.isfinite(deformation)
            fitted = keep if keep is not None else np.zeros(len(self.samples), dtype=bool)
            force = np.array([smp.force_n for smp in self.samples])
            curve = curve_rows(deformation[measured], force[measured], fitted[measured])
        else:
            curve = ()
        peak = max([smp.pad_max_n for smp in self.samples] or [0.0]) or None
        gaps = [g for g in self.gaps if g is not None]
        closed = max(0.0, gaps[0] - gaps[-1]) if len(gaps) >= 2 and len(gaps) == len(self.samples) else None
        return StiffnessEstimate(width_mm=item.width_mm, depth_mm=item.depth_mm, height_mm=item.height_mm,
                                 mass_g=item.mass_g, volume_mm3=item.volume_mm3, geometry=item.source, refused=reason,
                                 samples=len(self.samples), curve=curve, peak_pad_n=peak, gap_closed_mm=closed)
