# Hamburger steak: 110 g, fatty (mu ~ 0.2), soft (E ~ 60 kPa), only 20 mm thick so the pads hold
# it near the fingertips (the paper's failure: small contact area, it slipped during the lift).
# It needs N >= 0.11 * 14.8 / (2 * 0.2) = 4 N per pad: more than a visual stop leaves, so the drop
# guard's tightening carries it: small drop threshold, more and larger tightening steps.
recipe: hamburger_steak
version: 1
description: Heavy, slippery, soft patty.
extends: base/food.yaml
object: {sim: hamburger_steak}
params:
  contact_stall_frames: 0     # soft / light: the finger never stalls before damage; vision alone
  contact_overlap_px: 40      # ... with a larger overlap, past the eye-in-hand perspective overlap
  # the soft patty keeps yielding slowly after contact: count the hand as stopped (IfG1) only when
  # each finger centroid moves under ~0.045 px per frame (IfG1 < 0.004 px^2), i.e. the pads bear
  # the ~4 N it needs instead of stopping at the first slow-down (0.02 left ~2 N: it slipped out)
  squeeze: {ifg1: 0.004, ifg2: 8.0, ifg3: 0.6, ifg4: 0.15}
  drop_px: 3.0
  shake_speed_mm_s: 300       # the disturbing legs' top speed, stroke and count (transport's defaults)
  shake_amplitude_mm: 15
  shake_cycles: 2
  shake_axis: y
  tighten_step: 0.05
  max_tightens: 5
  lift_off_mm: 0
  lift_off_speed_mm_s: 5
  guard_settle_frames: 4
tree:
  sequence:
    memory: true
    children:
      - include: subtrees/prepare.yaml
        with: {grasp_pose: $grasp_pose}
      - retry:
          attempts: 3
          child:
            sequence:
              memory: true
              children:
                - include: subtrees/grasp.yaml
                  with: {thresholds: $squeeze, contact_speed: $contact_speed, contact_stall_frames: $contact_stall_frames,
                         contact_overlap_px: $contact_overlap_px, squeeze_speed: $squeeze_speed,
                         max_travel: $max_travel, rotation_deg: $squeeze_rotation_deg,
                         max_regrasps: $max_regrasps}
                - include: subtrees/transport.yaml
                  with: {place_pose: $place_pose, lift_mm: $lift_mm, lift_off_mm: $lift_off_mm,
                         lift_off_speed_mm_s: $lift_off_speed_mm_s, settle_frames: $guard_settle_frames,
                         disturbance: $disturbance,
                         max_accel_mm_s2: $shake_accel_mm_s2, max_speed_mm_s: $shake_speed_mm_s,
                         amplitude_mm: $shake_amplitude_mm, cycles: $shake_cycles, axis: $shake_axis, drop_px: $drop_px, rotation_deg: $rotation_deg,
                         on_detection: $on_detection, tighten_step: $tighten_step,
                         max_tightens: $max_tightens, place_drop_px: $place_drop_px,
                         place_on_detection: $place_on_detection, place_tighten_step: $place_tighten_step,
                         place_max_tightens: $place_max_tightens}
      - release: {}
