"""Every tunable of the perception pipeline, with unit, range and doc for recipe validation.

Recipes set these in their `perception:` section; each field is declared with `params.param`
(default, unit, range, doc), which the loader validates recipe values against.
"""

from __future__ import annotations

from dataclasses import dataclass

from vfgrasp_bt.core.errors import ParameterError
from vfgrasp_bt.core.params import check_fields, param


@dataclass(frozen=True)
class PerceptionSettings:
    """Tunables of segmentation, contact, tracking and the grasp indices (defaults suit a D405)."""

    background_frames: int = param(
        5, "1", (1, 200), "frames averaged into the background model (more beats sensor noise)")
    diff_threshold_grey: float = param(
        18.0, "1", (1, 255), "grey-level difference from the background that counts as changed")
    noise_sigma_factor: float = param(
        5.0, "1", (0, 50), "the grey threshold is at least this many background noise sigmas")
    diff_threshold_depth_mm: float = param(
        4.0, "mm", (0.1, None), "depth change towards the camera that counts as changed")
    min_object_area_px: float = param(
        150.0, "px^2", (1, None), "smallest region accepted as the object")
    morph_kernel_px: int = param(
        5, "px", (1, 31), "size of the elliptic opening / closing kernel applied to masks")
    hand_exclusion_px: int = param(
        3, "px", (0, 50), "hand pixels (now and in the background) grown by this are ignored in the difference")
    colour_min_saturation: int = param(
        40, "1", (0, 255), "pixels below this HSV saturation are achromatic for the hue clustering")
    colour_min_value: int = param(
        35, "1", (0, 255), "pixels below this HSV value are too dark for the hue clustering")
    hue_bin_min_fraction: float = param(
        0.004, "1", (0, 1), "hue bins holding at least this share of the object's pixels form clusters")
    min_cluster_fraction: float = param(
        0.04, "1", (0, 1), "a colour cluster needs at least this share of the object's pixels")
    colour_percentile: float = param(
        1.0, "1", (0, 25), "S and V ranges span these percentiles (low, 100 - low) of a cluster")
    hue_margin: int = param(3, "1", (0, 30), "hue bins added on each side of a cluster")
    sv_margin: int = param(25, "1", (0, 128), "added on each side of a cluster's S and V ranges")
    max_background_match: float = param(
        0.03, "1", (0, 1), "a colour cluster matching more of the empty scene than this share is dropped")
    depth_model_min_share: float = param(
        0.6, "1", (0, 1), "when no colour tells the object from the empty scene, it is segmented by depth "
        "(nearer than the background by diff_threshold_depth_mm) if at least this share of it stands out (0: never)")
    finger_split_x: float = param(
        0.5, "1", (0.05, 0.95), "image column (share of the width) between the left and right finger")
    min_finger_area_px: float = param(30.0, "px^2", (0, None), "smaller finger regions count as unseen")
    roi_margin_px: int = param(
        24, "px", (2, 400), "margin around last frame's hand / object boxes searched in this frame")
    contact_tolerance_px: int = param(
        2, "px", (0, 30), "band around the hand within which object pixels count as overlap")
    contact_threshold_px: float = param(
        12.0, "px", (0, None), "overlap (pixels) above which a finger is in contact")
    lk_window_px: int = param(
        11, "px", (5, 61), "Lucas-Kanade window side (smaller is cheaper; 11 keeps the tracking error below a pixel)")
    lk_levels: int = param(1, "1", (0, 6), "Lucas-Kanade pyramid levels above the base image")
    lk_iterations: int = param(10, "1", (1, 100), "Lucas-Kanade iterations per level")
    lk_epsilon_px: float = param(0.03, "px", (0.0001, 1), "Lucas-Kanade convergence step")
    lk_max_error: float = param(
        25.0, "1", (0, None), "tracked points with a larger Lucas-Kanade error are dropped")
    track_points: int = param(300, "1", (4, 10000), "points tracked on the object for IfG3")
    contour_point_share: float = param(
        0.3, "1", (0, 1), "share of the tracked points placed on the object contour; the rest inside")
    track_mask_tolerance_px: int = param(
        2, "px", (0, 50), "tracked points farther than this outside the object's mask are dropped")
    max_point_step_mm: float = param(
        30.0, "mm", (0, None), "a tracked point moving farther than this in one frame has bad depth")
    reseed_share: float = param(
        0.5, "1", (0, 1), "re-seed the tracked points when fewer than this share of them remain")
    depth_min_mm: float = param(70.0, "mm", (0, None), "nearer depth readings are invalid")
    depth_max_mm: float = param(1000.0, "mm", (0, None), "farther depth readings are invalid")
    ifg1_warmup_frames: int = param(
        3, "1", (0, 1000), "IfG1 is never satisfied in this many frames after the squeeze starts")
    ifg1_window_frames: int = param(
        3, "1", (1, 1000), "IfG1 must stay below its threshold this many frames in a row")
    ifg3_hand_still_px2: float = param(
        0.0, "px^2", (0, None), "IfG3 counts only in frames where the hand's centroids moved less than this "
        "(summed squares, as IfG1): fingers that jump (a grip relaxing as the squeeze starts) carry the whole "
        "item along, which is no deformation (0, the default: always counts; a squeeze stopped early is "
        "safe, the hold rises when the item slips, while one that runs on past a fragile item's first "
        "deformation crushes it)")

    def __post_init__(self) -> None:
        check_fields(self)
        if self.depth_max_mm <= self.depth_min_mm:
            raise ParameterError("depth_max_mm", f"{self.depth_max_mm:g} mm must exceed depth_min_mm "
                                                 f"{self.depth_min_mm:g} mm")
