# Potato chip: 2 g, brittle (breaks at ~3 N pad force), curved. Any index must stop the squeeze
# early and the closing must be slow: at 0.03 closure/s a blocked finger adds ~0.4 N per second.
# Its light weight needs almost no grip (N >= 0.002 * 14.8 / 1.0 = 0.03 N). The paper's failure:
# the chip changed posture during the squeeze; watching its turn (8 deg) asks for a regrasp.
#
# Where the pads meet it matters more than the force: a convex chip pressed above its equator is
# wedged out downward (contact normal steeper than atan(mu 0.5) = 27 deg) and creeps out of the
# pads in the carry. So the hand approaches low with the fingers pre-shaped (preshape_closure lifts
# the fingertips clear of the table and tilts the pads inward), the regrasp opens only to that
# pre-shape, and the converging pad faces meet the rim under its equator and carry it from below.
#
# An off-centre chip pivots about the first finger that touches it while the other closes (the
# paper's changed posture): close_until_contact watches the turn too (the chip's tracked texture in
# the hand frame, the squeeze's own measure) and asks for a regrasp past 8 deg. A chip the lift leaves
# on the table (the fingers slide up over it; the lift follows its top in depth and it never rose
# left_behind_mm) is regrasped too; one lost after it rose is a drop and ends the run.
recipe: potato_chip
version: 1
description: Light, brittle, curved chip.
extends: base/visual_grasp.yaml
object: {sim: potato_chip}
limits:
  max_current_ma: 300          # caps the tendon at ~13 N whatever a behaviour asks
  max_grip_force_n: 1.8        # it breaks at ~3 N a pad (less for a weaker chip); carrying it needs ~0.03 N
params:
  grasp_pose: {z_mm: 12}
  place_pose: {z_mm: 12}
  preshape_closure: 0.13
  carry_height_mm: 20
  set_down_speed_per_s: 0.05
  left_behind_mm: 3           # a chip lost in the lift that never rose 3 mm was left on the table: regrasp it
  regrasp_max_shift_mm: 35    # the chip is 55 mm long across the 20 mm pads: re-centre up to ~its half length
  contact_stall_frames: 0     # soft / light: the finger never stalls before damage; vision alone
  contact_overlap_px: 40      # ... with a larger overlap, past the eye-in-hand perspective overlap
  squeeze_speed: 0.03
  max_travel: 0.12
  squeeze_rotation_deg: 8.0
  squeeze_rotation_from: tracked   # the chip's texture in the hand frame: its image axis is foreshortened, occluded noise
  squeeze_settle_frames: 4    # the chip settling in the first frames (a rigid move) reads 0.4-0.7 mm of IfG3
  squeeze_thresholds: {ifg1: 0.01, ifg2: 5.0, ifg3: 0.4, ifg4: 0.08}
