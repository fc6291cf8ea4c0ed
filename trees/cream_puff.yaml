# Cream puff: very soft (E ~ 8 kPa), 30 g, crushes permanently beyond 15 % strain or 4 N. The
# surface moves with the pads as soon as they press (IfG3) and the puff bulges over the fingers
# (IfG4), long before the hand would stop (IfG1 never fires on a soft body before damage).
# N >= 0.03 * 14.8 / (2 * 0.6) = 0.4 N per pad.
recipe: cream_puff
version: 1
description: Very soft choux pastry.
extends: base/food.yaml
object: {sim: cream_puff}
limits: {max_current_ma: 350}
params:
  contact_stall_frames: 0     # soft / light: the finger never stalls before damage; vision alone
  contact_overlap_px: 40      # ... with a larger overlap, past the eye-in-hand perspective overlap
  grasp_pose: {x_mm: 300, y_mm: 0, z_mm: 21, r_deg: 0}   # pads at half the 42 mm height
  place_pose: {x_mm: 300, y_mm: 120, z_mm: 21, r_deg: 0}   # the grasp height: set down, not dropped
  squeeze_speed: 0.04
  # IfG3 0.45 mm: an off-centre puff (seed 9: the right finger touches at closure 0.10, the left at
  # 0.14) shifts as the second finger presses and read 0.37 after 15 frames, ending the squeeze at
  # 1.3 N with a grip that slipped out in the lift; at 0.45 IfG4 (the bulge) ends it, seeds 0-9 carried
  squeeze: {ifg1: 0.01, ifg2: 8.0, ifg3: 0.45, ifg4: 0.08}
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
                  with: {place_pose: $place_pose, lift_mm: $lift_mm, disturbance: $disturbance,
                         max_accel_mm_s2: $shake_accel_mm_s2, drop_px: $drop_px, rotation_deg: $rotation_deg,
                         on_detection: $on_detection, tighten_step: $tighten_step,
                         max_tightens: $max_tightens, place_drop_px: $place_drop_px,
                         place_on_detection: $place_on_detection, place_tighten_step: $place_tighten_step,
                         place_max_tightens: $place_max_tightens}
      - release: {}
