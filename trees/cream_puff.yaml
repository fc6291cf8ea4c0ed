# Cream puff: very soft (E ~ 8 kPa), 30 g, crushes permanently beyond 15 % strain or 4 N. The
# surface moves with the pads as soon as they press (IfG3) and the puff bulges over the fingers
# (IfG4), long before the hand would stop (IfG1 never fires on a soft body before damage).
# N >= 0.03 * 14.8 / (2 * 0.6) = 0.4 N per pad.
recipe: cream_puff
version: 1
description: Very soft choux pastry.
extends: base/visual_grasp.yaml
object: {sim: cream_puff}
limits:
  max_current_ma: 350
  max_grip_force_n: 2.6        # crushed past ~4 N a pad (less for a softer puff); the squeeze ends at 1-2 N
params:
  contact_stall_frames: 0     # soft / light: the finger never stalls before damage; vision alone
  contact_overlap_px: 40      # ... with a larger overlap, past the eye-in-hand perspective overlap
  grasp_pose: {z_mm: 21}      # pads at half the 42 mm height
  place_pose: {z_mm: 21}      # the grasp height: set down, not dropped
  squeeze_speed: 0.04
  # IfG3 0.45 mm: an off-centre puff shifts as the second finger presses and reads ~0.4 mm, which at a
  # lower threshold ends the squeeze at ~1.3 N, a grip that slips out in the lift; at 0.45 the bulge
  # (IfG4) ends it
  squeeze_thresholds: {ifg1: 0.01, ifg3: 0.45, ifg4: 0.08}
  squeeze_max_strain: 0.15
