# The food line's limits and parameters: every food recipe extends this file (the visual-grasp
# products through base/visual_grasp.yaml) and overrides only what differs.
#
# A parameter set to null is not set here: the subtree it is passed to keeps its own declared value
# (subtrees/transport.yaml's carry height), and a stage keeps its declared default (`vfgrasp
# behaviours` lists them; `vfgrasp explain RECIPE` shows every value and where it came from).
# A product sets it to change that value.
#
# Why these numbers (simulated cell: D405 at 424x240 px, 30 fps, ~12 cm from the fingertips,
# so ~1.8 px per mm at the object; T-42-like fingers travel ~60 mm from open to closed):
# - squeeze speed 0.05 closure/s moves a free finger ~3 mm/s = ~0.1 mm = ~0.18 px per frame, so a
#   hand that still closes freely has IfG1 ~ 2 * 0.18^2 = 0.065 px^2 per frame. A blocked hand is
#   not at 0: the compliant fingers keep bending and the centroids jitter (a blocked hand on the
#   rigid potato chip at 0.03 closure/s reads 0.010-0.031 px^2 per frame while the pad force rises
#   ~1 N/s). IfG1's threshold 0.02 px^2 (held for the window of frames in the perception settings,
#   after the warm-up) sits between the two, closer to the blocked side: a factor ~3 below free closing.
# - IfG2 (object pushed by the passive joints) 8 px: ~4.4 mm of object travel, more than contact
#   jitter (the overlap band is 2 px) and well under a finger width.
# - IfG3 (3D deformation, mean per-frame point motion) 0.6 mm: the pads advance only ~0.1 mm per
#   frame, so the index passes 0.6 mm only when the surface moves ~6x faster than the pads close
#   (a dent / bulge giving way). A rigid item settling between the pads in the first squeeze frames
#   reads 0.4-0.7 mm (a rigid body moving, not deforming): a recipe for a rigid brittle item should
#   not rely on IfG3 alone.
# - IfG4 (hand hidden by a bulging object) 0.15 of the object's area.
recipe: food-base
version: 1
description: Limits and parameters for food items on the visual-feedback cell.
limits:
  max_closure: 0.95
  max_current_ma: 700
  max_grip_force_n: 10         # per finger, from the cell's force estimate: a product recipe sets its own under its damage force
  max_closure_speed_per_s: 1.0
  max_arm_speed_mm_s: 400
params:
  grasp_pose: {x_mm: 300, y_mm: 0, z_mm: 16, r_deg: 0}
  place_pose: {x_mm: 300, y_mm: 120, z_mm: 16, r_deg: 0}   # at the grasp height: set down, not dropped
  preshape_closure: null       # the fingers' opening while waiting, regrasping, setting down and at the end
  # close until contact
  contact_speed: 0.3
  contact_stall_frames: null   # a finger counts as stopped over this many frames...
  contact_stall_closure: null  # ...when it closed less than this (eye-in-hand views overlap early: it must stop)
  contact_overlap_px: 12
  # squeeze
  squeeze_speed: 0.05
  squeeze_thresholds: {ifg1: 0.02, ifg2: 8.0, ifg3: 0.6, ifg4: 0.15}
  max_travel: 0.3
  squeeze_rotation_deg: null   # an object turn while closing or squeezing that asks for a regrasp (null: off)
  squeeze_rotation_from: null
  squeeze_max_strain: null     # hold where the item's compression since contact reaches this share of its width
  squeeze_settle_frames: null  # frames after contact before the indices start (the item settles)
  # regrasp
  max_regrasps: null
  centre_first: null           # centre the open hand on the item before the fingers first close
  regrasp_max_shift_mm: null
  left_behind_mm: null         # an item lost in the lift that never rose this far was left on the table
  # lift
  lift_mm: null
  lift_off_mm: null            # the lift's first mm at lift_off_speed_mm_s (a slow start)
  lift_off_speed_mm_s: null
  disturbance: shake           # lift at 1 m/s^2, then quick sideways strokes (paper-like disturbance)
  shake_accel_mm_s2: 5000      # the strokes' acceleration (0.5 g)
  shake_speed_mm_s: null       # the strokes' top speed, length, count and direction
  shake_amplitude_mm: null
  shake_cycles: null
  shake_axis: null
  drop_px: 5.0
  rotation_deg: null
  on_detection: null           # what a drop or rotation detection does: tighten | fail | ignore
  tighten_step: null
  max_tightens: null
  guard_settle_frames: null    # after a tightening the lift's guards pause this many frames
  # place
  carry_height_mm: null        # the carry ends this far above the place pose
  set_down_speed_per_s: null   # open slowly at the place pose to set the item down (null: keep the grip)
  place_drop_px: null          # the place's own drop guard (0: off); a 'guard off' variant sets both
  place_on_detection: null
  place_tighten_step: null
  place_max_tightens: null
  touchdown_mm: null           # the descent ends where the item stays on the table while the hand goes down
  place_slow_last_mm: null     # the descent's last mm go slowly (an impact on the table grows with the speed)
