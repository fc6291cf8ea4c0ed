"""Stiffness recognition and hold-force choice (method B, adapted to the two-finger cell). Pure.

- `fit_hooke`: least-squares line F = k * d + b through (deformation mm, force N) samples, with
  its residual, R^2 and the slope's standard error.
- `assess`: accept or refuse a fit (too few points, too little deformation range, poor R^2, too
  uncertain a slope), and the one special case the method needs: an object that does not
  deform measurably under the probe force is "hard" with a lower bound on k, not a poor fit.
- `assess_compression`: the same for a compression measured at the contact, where a gap that
  grows while the force rises (an item riding up) is no compression either: hard.
- `effective_modulus_pa`: Young's modulus from k and the contact geometry, modelling the squeezed
  object as a block compressed between the pads: k = E * A / L  =>  E = k * L / A; or ("punch")
  with L capped at sqrt(pi A), for objects much longer than the pads' patch.
- `classify`: soft / medium / hard by the modulus.
- `choose_hold_force`: the force F* per finger with 2 mu F* >= s m (g + a) (it carries the object)
  and F*/k <= the allowed deformation (it does not crush it), or a clear error when none exists.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vfgrasp_bt.core.errors import VfgraspError

G_M_S2 = 9.81
CLASSES = ("soft", "medium", "hard")


class PoorFit(VfgraspError):
    """The squeeze data do not support a stiffness estimate; the message says why."""


class NoFeasibleForce(VfgraspError):
    """No grip force both carries the object and keeps its deformation under the allowance."""


@dataclass(frozen=True)
class HookeFit:
    """F = stiffness * d + offset, fitted by least squares."""

    stiffness_n_per_mm: float
    offset_n: float
    residual_rms_n: float
    r2: float
    stderr_n_per_mm: float
    n_points: int
    deformation_span_mm: float
    force_span_n: float

    @property
    def relative_stderr(self) -> float:
        """Standard error of the slope relative to the slope (inf when the slope is not positive)."""
        if self.stiffness_n_per_mm <= 0:
            return math.inf
        return self.stderr_n_per_mm / self.stiffness_n_per_mm

    @property
    def confidence(self) -> float:
        """0..1: R^2 discounted by the slope's relative uncertainty (1 = a perfect line)."""
        if not math.isfinite(self.relative_stderr):
            return 0.0
        return max(0.0, min(1.0, self.r2 * (1.0 - min(1.0, self.relative_stderr))))


def fit_hooke(deformation_mm: Sequence[float], force_n: Sequence[float]) -> HookeFit:
    """Ordinary least squares of force on deformation (the deformation comes from encoders and
    is the more precise variable). Needs at least 2 points; R^2 is 0 when the force is constant."""
    d = np.asarray(deformation_mm, dtype=float)
    f = np.asarray(force_n, dtype=float)
    if d.shape != f.shape or d.ndim != 1:
        raise ValueError(f"deformation and force must be equal-length 1-D series, got {d.shape} and {f.shape}")
    n = int(d.size)
    if n < 2:
        raise PoorFit(f"{n} sample(s): a stiffness fit needs at least 2")
    if not (np.all(np.isfinite(d)) and np.all(np.isfinite(f))):
        raise PoorFit("the squeeze samples contain non-finite values")
    dm, fm = d.mean(), f.mean()
    sxx = float(np.sum((d - dm) ** 2))
    syy = float(np.sum((f - fm) ** 2))
    if sxx <= 0.0:
        return HookeFit(math.inf, float(fm), float(np.sqrt(syy / n)), 0.0, math.inf, n, 0.0,
                        float(f.max() - f.min()))
    k = float(np.sum((d - dm) * (f - fm)) / sxx)
    b = float(fm - k * dm)
    res = f - (k * d + b)
    ssr = float(np.sum(res ** 2))
    r2 = 1.0 - ssr / syy if syy > 0 else 0.0
    stderr = math.sqrt(ssr / (n - 2) / sxx) if n > 2 else math.inf
    return HookeFit(k, b, math.sqrt(ssr / n), r2, stderr, n, float(d.max() - d.min()), float(f.max() - f.min()))


@dataclass(frozen=True)
class FitCriteria:
    """When a fit is good enough to classify."""

    min_points: int = 4
    min_r2: float = 0.85
    max_relative_stderr: float = 0.2
    resolution_mm: float = 0.05      # deformation the measurement can resolve
    min_force_span_n: float = 0.3    # force change needed to call an object hard


@dataclass(frozen=True)
class StiffnessAssessment:
    """An accepted stiffness: k (N/mm), or for a hard object a lower bound on k (`bound`)."""

    stiffness_n_per_mm: float
    bound: bool
    fit: HookeFit
    yield_force_n: float | None = None   # the force at which the item began to move or give way in the grip

    @property
    def confidence(self) -> float:
        return 1.0 if self.bound else self.fit.confidence


def assess(fit: HookeFit, criteria: FitCriteria = FitCriteria()) -> StiffnessAssessment:
    """Accept a fit or raise PoorFit saying which criterion failed, with the values."""
    c = criteria
    if fit.deformation_span_mm < c.resolution_mm:
        if fit.force_span_n >= c.min_force_span_n:
            # The force rose while the object did not deform measurably: hard, k > dF / resolution.
            return StiffnessAssessment(fit.force_span_n / c.resolution_mm, True, fit)
        raise PoorFit(f"neither deformation ({fit.deformation_span_mm:.2f} mm, resolution "
                      f"{c.resolution_mm:g} mm) nor force ({fit.force_span_n:.2f} N, needs "
                      f"{c.min_force_span_n:g} N) changed during the squeeze")
    if fit.n_points < c.min_points:
        raise PoorFit(f"only {fit.n_points} samples, at least {c.min_points} are needed")
    if fit.stiffness_n_per_mm <= 0:
        raise PoorFit(f"force did not rise with deformation (slope {fit.stiffness_n_per_mm:.3g} N/mm)")
    if fit.r2 < c.min_r2:
        raise PoorFit(f"poor Hooke's-law fit: R^2 {fit.r2:.2f} is below {c.min_r2:g} "
                      f"(residual {fit.residual_rms_n:.2f} N over {fit.n_points} samples)")
    if fit.relative_stderr > c.max_relative_stderr:
        raise PoorFit(f"stiffness too uncertain: standard error {100 * fit.relative_stderr:.0f} % of the "
                      f"slope, more than {100 * c.max_relative_stderr:.0f} %")
    return StiffnessAssessment(fit.stiffness_n_per_mm, False, fit)


def assess_compression(deformation_mm: Sequence[float], force_n: Sequence[float],
                       criteria: FitCriteria = FitCriteria()) -> StiffnessAssessment:
    """`assess` for a deformation measured at the contact (compression from the first sample):
    when the compression never exceeds the resolution while the force rose by `min_force_span_n`,
    the object is hard (k > dF / resolution), even if the measured gap grew (an item riding up
    between converging pads opens the gap at the contact: that is not negative compression).
    Otherwise the least-squares fit is assessed as usual."""
    d = np.asarray(deformation_mm, dtype=float)
    f = np.asarray(force_n, dtype=float)
    fit = fit_hooke(d, f)
    compression = float(np.max(d - d[0]))
    rise = float(f.max() - f[0])
    if compression < criteria.resolution_mm and rise >= criteria.min_force_span_n:
        return StiffnessAssessment(rise / criteria.resolution_mm, True, fit)
    return assess(fit, criteria)


@dataclass(frozen=True)
class ContactGeometry:
    """What the squeeze compresses: the object's width along the closing axis (its length L in
    the spring model) and the contact patch on each pad (A = contact_width x contact_height)."""

    width_mm: float
    contact_width_mm: float
    contact_height_mm: float

    @property
    def area_mm2(self) -> float:
        return self.contact_width_mm * self.contact_height_mm


def contact_geometry(width_mm: float, depth_mm: float, height_mm: float, pad_width_mm: float,
                     pad_length_mm: float) -> ContactGeometry:
    """The contact patch is the object's cross-section seen by a pad, cut to the pad's size."""
    for name, v in (("width_mm", width_mm), ("depth_mm", depth_mm), ("height_mm", height_mm),
                    ("pad_width_mm", pad_width_mm), ("pad_length_mm", pad_length_mm)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"contact geometry: {name} must be a positive number, got {v!r}")
    return ContactGeometry(width_mm, min(depth_mm, pad_width_mm), min(height_mm, pad_length_mm))


MODULUS_MODELS = ("block", "punch")


def effective_modulus_pa(stiffness_n_per_mm: float, geometry: ContactGeometry, model: str = "block") -> float:
    """E = k L / A. With k in N/mm, L in mm, A in mm^2: E in N/mm^2 = MPa.

    - "block": L is the object's width (a block squeezed between plates over the whole patch).
    - "punch": L is at most sqrt(pi A). An object much longer than the pads' patch is not
      compressed along its whole length: the strain stays near the contacts (Saint-Venant), each
      pad presses like a flat punch on an elastic body (Boussinesq: k = 2 a E for a patch of radius
      a = sqrt(A / pi)), the two in series k = a E = E A / sqrt(pi A). A short object is a block.
      Poisson's ratio is not known: E stands for the plane-strain modulus E / (1 - nu^2)."""
    if model == "block":
        length = geometry.width_mm
    elif model == "punch":
        length = min(geometry.width_mm, math.sqrt(math.pi * geometry.area_mm2))
    else:
        raise ValueError(f"modulus model must be one of {', '.join(MODULUS_MODELS)}, got {model!r}")
    return stiffness_n_per_mm * length / geometry.area_mm2 * 1e6


@dataclass(frozen=True)
class ClassBounds:
    """Modulus class boundaries: soft below `soft_below_pa`, hard from `hard_from_pa`."""

    soft_below_pa: float = 6.0e4
    hard_from_pa: float = 1.0e6

    def __post_init__(self) -> None:
        if not 0 < self.soft_below_pa < self.hard_from_pa:
            raise ValueError(f"class bounds must satisfy 0 < soft_below_pa ({self.soft_below_pa:g}) < "
                             f"hard_from_pa ({self.hard_from_pa:g})")


def classify(modulus_pa: float, bounds: ClassBounds = ClassBounds()) -> str:
    if modulus_pa < bounds.soft_below_pa:
        return "soft"
    if modulus_pa < bounds.hard_from_pa:
        return "medium"
    return "hard"


def estimate_mass_g(width_mm: float, depth_mm: float, height_mm: float, density_g_cm3: float = 1.0,
                    fill: float = math.pi / 6) -> float:
    """Mass of an item from its bounding box: volume x fill factor (pi/6 = an ellipsoid) x density."""
    return width_mm * depth_mm * height_mm / 1000.0 * fill * density_g_cm3


@dataclass(frozen=True)
class HoldForce:
    """The chosen force per finger and the interval it was chosen from."""

    force_n: float
    carry_min_n: float
    deform_max_n: float
    predicted_deformation_mm: float


def choose_hold_force(stiffness_n_per_mm: float, allowed_deformation_mm: float, mass_kg: float,
                      friction: float, accel_m_s2: float, safety: float = 1.5, hand_max_n: float = math.inf,
                      min_force_n: float = 0.0) -> HoldForce:
    """F* = F_carry = max(min_force, safety m (g + a) / (2 mu)): the least force that carries the
    object with the safety factor (the gentlest grip), checked against F_deform = min(k d_allow,
    hand limit). Raises NoFeasibleForce, naming the numbers, when F_carry > F_deform.
    """
    for name, v in (("allowed_deformation_mm", allowed_deformation_mm), ("mass_kg", mass_kg),
                    ("friction", friction), ("safety", safety)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"hold force: {name} must be a positive number, got {v!r}")
    if not (stiffness_n_per_mm > 0):
        raise ValueError(f"hold force: stiffness must be positive, got {stiffness_n_per_mm!r} N/mm")
    carry = max(min_force_n, safety * mass_kg * (G_M_S2 + max(0.0, accel_m_s2)) / (2.0 * friction))
    by_deformation = stiffness_n_per_mm * allowed_deformation_mm
    deform_max = min(by_deformation, hand_max_n)
    if carry > deform_max:
        what = (f"the allowed deformation {allowed_deformation_mm:.2f} mm at {stiffness_n_per_mm:.3g} N/mm "
                f"allows at most {by_deformation:.2f} N" if by_deformation <= hand_max_n
                else f"the hand can give at most {hand_max_n:.2f} N")
        raise NoFeasibleForce(
            f"no grip force fits: carrying {1000 * mass_kg:.0f} g at {accel_m_s2:g} m/s^2 with friction "
            f"{friction:g} needs at least {carry:.2f} N per finger, but {what}")
    return HoldForce(carry, carry, deform_max, carry / stiffness_n_per_mm)


@dataclass(frozen=True)
class SeriesCorrected:
    """The object's stiffness once the hand's own compliance in series is taken off."""

    stiffness_n_per_mm: float
    bound: bool
    measured_n_per_mm: float
    hand_n_per_mm: float


def remove_hand_compliance(measured_n_per_mm: float, hand_n_per_mm: float, spread: float) -> SeriesCorrected:
    """1/k_object = 1/k_measured - 1/k_hand (springs in series). When the measured compliance is
    not above the hand's by more than `spread` (the hand calibration's own scatter), the object is
    indistinguishable from rigid: k is then the lower bound k_hand / spread (inf when spread is 0).
    A hand of stiffness 0 or inf means no measurable hand compliance: k is the measured one."""
    if not (measured_n_per_mm > 0):
        raise ValueError(f"measured stiffness must be positive, got {measured_n_per_mm!r} N/mm")
    if not (hand_n_per_mm > 0) or not math.isfinite(hand_n_per_mm):
        return SeriesCorrected(measured_n_per_mm, False, measured_n_per_mm, math.inf)
    c_hand = 1.0 / hand_n_per_mm
    c_object = 1.0 / measured_n_per_mm - c_hand
    if c_object <= max(0.0, spread) * c_hand:
        bound = hand_n_per_mm / spread if spread > 0 else math.inf
        return SeriesCorrected(max(bound, measured_n_per_mm), True, measured_n_per_mm, hand_n_per_mm)
    return SeriesCorrected(1.0 / c_object, False, measured_n_per_mm, hand_n_per_mm)


def volume_mm3(heights_mm: np.ndarray, pixel_area_mm2: np.ndarray) -> float:
    """An item's volume from a top view: the sum over its pixels of height above the table times
    the pixel's footprint (both arrays over the item's pixels)."""
    h = np.clip(np.asarray(heights_mm, dtype=float), 0.0, None)
    return float(np.sum(h * np.asarray(pixel_area_mm2, dtype=float)))


def carry_force_n(mass_kg: float, friction: float, accel_m_s2: float, safety: float = 1.5,
                  min_force_n: float = 0.0) -> float:
    """The least force per finger with 2 mu F >= safety m (g + a)."""
    return max(min_force_n, safety * mass_kg * (G_M_S2 + max(0.0, accel_m_s2)) / (2.0 * friction))


def gentlest_hold(stiffness_n_per_mm: float, allowed_deformation_mm: float, hand_max_n: float = math.inf,
                  min_force_n: float = 0.0) -> HoldForce:
    """When nothing both carries and spares the product: the most force the deformation allowance
    (and the hand) permits, never below `min_force_n`."""
    limit = min(stiffness_n_per_mm * allowed_deformation_mm, hand_max_n)
    force = max(min_force_n, limit)
    return HoldForce(force, math.nan, limit, force / stiffness_n_per_mm)
