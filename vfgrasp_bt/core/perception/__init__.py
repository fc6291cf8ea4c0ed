"""The visual feedback method (method.md section A) as pure numpy/OpenCV functions and small
trackers: arrays and dataclasses in, frozen dataclasses out; no py_trees, no I/O.

Modules: settings (tunables), background (the empty scene, object detection by difference),
colour_model (the object's HSV clusters), segmentation (hand and fingers, the object's region), contact, pipeline (per-frame `Perceiver` on regions of interest), tracking (LK points
in 3D), ifg (IfG1-IfG4), guards (drop, rotation), geometry, overlay, synthetic (test scenes),
naive (the full-frame reference).
"""
