# Toy cupcake: rigid, 30 g, brown cup and pink frosting (two hue clusters). Hard surface: IfG1 /
# IfG2 end the squeeze. The paper saw one near-drop (fingers did not conform to the cup's taper):
# the drop guard's tightening is the answer. N >= 0.03 * 14.8 / (2 * 0.45) = 0.5 N per pad.
recipe: toy_cupcake
version: 1
description: Rigid two-colour toy cupcake, 55 mm across, 50 mm high.
extends: base/food.yaml
object: {sim: toy_cupcake}
params:
  grasp_pose: {x_mm: 300, y_mm: 0, z_mm: 25, r_deg: 0}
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
