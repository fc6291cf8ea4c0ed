# Defaults and limits every food recipe extends. A product recipe overrides only what differs.
#
# Why these numbers (simulated cell: D405 at 424x240 px, 30 fps, ~12 cm from the fingertips,
# so ~1.8 px per mm at the object; T-42-like fingers travel ~60 mm from open to closed):
# - squeeze speed 0.05 closure/s moves a free finger ~3 mm/s = ~0.1 mm = ~0.18 px per frame, so a
#   hand that still closes freely has IfG1 ~ 2 * 0.18^2 = 0.065 px^2 per frame. A blocked hand is
#   not at 0: the compliant fingers keep bending and the centroids jitter; measured on the rigid
#   potato chip (0.03 closure/s) 0.010-0.031 px^2 per frame while the pad force rose ~1 N/s.
#   IfG1's threshold 0.02 px^2 (held for the window of frames in the perception settings, after
#   the warm-up) sits between the two, closer to the blocked side: a factor ~3 below free closing.
# - IfG2 (object pushed by the passive joints) 8 px: ~4.4 mm of object travel, more than contact
#   jitter (the overlap band is 2 px) and well under a finger width.
# - IfG3 (3D deformation, mean per-frame point motion) 0.6 mm: the pads advance only ~0.1 mm per
#   frame, so the index passes 0.6 mm only when the surface moves ~6x faster than the pads close
#   (a dent / bulge giving way). Caveat measured on rigid items: the first squeeze frames, while
#   the item settles between the pads, read 0.4-0.7 mm (a rigid body moving, not deforming); a
#   recipe for a rigid brittle item should not rely on IfG3.
# - IfG4 (hand hidden by a bulging object) 0.15 of the object's area.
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
  place_drop_px: 6.0           # the place's own drop guard (0: off); a 'guard off' variant sets both
  place_on_detection: tighten
  place_tighten_step: 0.03
  place_max_tightens: 3
  max_regrasps: 2
