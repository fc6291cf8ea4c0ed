"""The visual feedback method (docs/method.md §1-§8) as pure numpy/OpenCV functions and small
trackers: arrays and dataclasses in, frozen dataclasses out; no py_trees, no I/O.

Modules: settings (tunables), segmentation (background, object detection and colour model, hand
and fingers), contact, pipeline (per-frame `Perceiver` on regions of interest), tracking (LK points
in 3D), ifg (IfG1-IfG4), guards (drop, rotation), geometry, overlay, synthetic (test scenes),
naive (the full-frame reference).
"""
