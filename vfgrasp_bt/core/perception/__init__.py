"""The visual feedback method (docs/method.md §1-§8) as pure numpy/OpenCV functions and small
trackers: arrays and dataclasses in, frozen dataclasses out; no py_trees, no I/O.

Modules: settings (tunables), background (the empty scene, object detection by difference),
colour_model (the object's HSV clusters), segmentation (hand and fingers, the object's region),
contact, touch (contact confirmed by stall, force or push-back), pipeline (per-frame `Perceiver`
on regions of interest), tracking (LK points in 3D), ifg (IfG1-IfG4 and the grasp decision),
guards (drop, rotation), grip_watch (the in-hand watch while carrying), turn (the object's turn
while the fingers close and squeeze), item_position (the item's top, rise and offset against the
hand), geometry, overlay, synthetic (test scenes), naive (the full-frame reference).
"""
