# Hamburger steak: 110 g, fatty (mu ~ 0.2), soft (E ~ 60 kPa), only 20 mm thick so the pads hold
# it near the fingertips (the paper's failure: small contact area, it slipped during the lift).
# It needs N >= 0.11 * 14.8 / (2 * 0.2) = 4 N per pad: more than a visual stop leaves, so the drop
# guard's tightening carries it: small drop threshold, more and larger tightening steps.
recipe: hamburger_steak
version: 1
description: Heavy, slippery, soft patty.
extends: base/visual_grasp.yaml
object: {sim: hamburger_steak}
limits: {max_grip_force_n: 12}   # it needs ~4 N a pad (and tightenings); damaged past ~20 N
params:
  contact_stall_frames: 0     # soft / light: the finger never stalls before damage; vision alone
  contact_overlap_px: 40      # ... with a larger overlap, past the eye-in-hand perspective overlap
  # the soft patty keeps yielding slowly after contact: count the hand as stopped (IfG1) only when
  # each finger centroid moves under ~0.045 px per frame (IfG1 < 0.004 px^2), i.e. the pads bear
  # the ~4 N it needs instead of stopping at the first slow-down (the food line's 0.02 leaves ~2 N)
  squeeze_thresholds: {ifg1: 0.004}
  drop_px: 3.0
  tighten_step: 0.05
  max_tightens: 5
