# Defaults and limits every food recipe extends. A product recipe overrides only what differs.
#
# Why these numbers (simulated cell: D405 at 424x240 px, 30 fps, ~12 cm from the fingertips,
# so ~1.8 px per mm at the object; T-42-like fingers travel ~60 mm from open to closed):
# - squeeze speed 0.12 closure/s moves a free finger ~7 mm/s = ~0.43 px per frame, so a hand that
#   still closes has IfG1 ~ 2 * 0.43^2 = 0.37 px^2 per frame; a blocked hand well under 0.1.
#   IfG1's threshold sits between: 0.1 px^2 (held for the window of frames in the perception
#   settings, after the warm-up).
# - IfG2 (object pushed by the passive joints) 4 px: ~2 mm of object travel, more than contact
#   jitter (the overlap band is 2 px) and far less than a finger width.
# - IfG3 (3D deformation, mean per-frame point motion) 0.25 mm: the pads advance ~0.2 mm per
#   frame, so a surface moving at least that fast with them is being dented.
# - IfG4 (hand hidden by a bulging object) 0.08 of the object's area.
recipe: food-base
version: 1
description: Defaults and limits for food items on the visual-feedback cell.
limits:
  max_closure: 0.95
  max_current_ma: 700
  max_closure_speed_per_s: 1.0
  max_arm_speed_mm_s: 400
params:
  grasp_pose: {x_mm: 300, y_mm: 0, z_mm: 16, r_deg: 0}
  place_pose: {x_mm: 300, y_mm: 120, z_mm: 16, r_deg: 0}   # at the grasp height: set down, not dropped
  contact_speed: 0.3
  contact_stall_frames: 3      # the finger must also stop closing (eye-in-hand views overlap early)
  contact_overlap_px: 12
  squeeze_speed: 0.05
  squeeze: {ifg1: 0.02, ifg2: 8.0, ifg3: 0.6, ifg4: 0.15}
  max_travel: 0.3
  squeeze_rotation_deg: 0.0
  lift_mm: 50
  disturbance: shake          # lift at 1 m/s^2, then quick sideways strokes (paper-like disturbance)
  shake_accel_mm_s2: 5000      # the strokes' acceleration (0.5 g)
  drop_px: 5.0
  rotation_deg: 8.0
  on_detection: tighten
  tighten_step: 0.03
  max_tightens: 3
  max_regrasps: 2
