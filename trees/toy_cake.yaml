# Toy cake: rigid plastic, 35 g, layered colours (sponge, cream, strawberry): the colour model
# needs several hue clusters. Hard surface: the hand stops when blocked (IfG1) or the passive
# joints push the cake (IfG2); it cannot deform, so IfG3/IfG4 stay low.
# Grip needed: 2 mu N >= m (g + a) -> N >= 0.035 * (9.8 + 5) / (2 * 0.5) = 0.5 N per pad.
recipe: toy_cake
version: 1
description: Rigid layered toy cake, 55 x 60 x 50 mm.
extends: base/food.yaml
object: {sim: toy_cake}
params:
  grasp_pose: {x_mm: 300, y_mm: 0, z_mm: 25, r_deg: 0}   # pads at half the 50 mm height
  place_pose: {x_mm: 300, y_mm: 120, z_mm: 25, r_deg: 0}   # the grasp height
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
