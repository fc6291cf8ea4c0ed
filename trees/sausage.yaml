# Sausage: firm skin, slightly elastic (E ~ 0.2 MPa), 47 g, lying across the fingers (24 mm thick).
# The pads cannot reach its mid-height without the fingertips touching the table, so the hand
# grasps as low as it may (TCP 16 mm: tips 1 mm above the table). IfG1 (stopped) or IfG3 (the
# skin dents) end the squeeze. N >= 0.047 * 14.8 / (2 * 0.5) = 0.7 N per pad.
recipe: sausage
version: 1
description: Firm skin, slightly elastic; lying across the fingers.
extends: base/food.yaml
object: {sim: sausage}
params:
  squeeze_settle_frames: 6
  contact_stall_closure: 0.002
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
                - sequence:
                    name: grasp
                    memory: true
                    children:
                      - regrasp: {max_regrasps: $max_regrasps}
                      - close_until_contact: {speed: $contact_speed, stall_frames: $contact_stall_frames,
                                              overlap_px: $contact_overlap_px, stall_closure: $contact_stall_closure}
                      - squeeze: {thresholds: $squeeze, speed: $squeeze_speed, max_travel: $max_travel,
                                  rotation_deg: $squeeze_rotation_deg, settle_frames: $squeeze_settle_frames}
                - include: subtrees/transport.yaml
                  with: {place_pose: $place_pose, lift_mm: $lift_mm, disturbance: $disturbance,
                         max_accel_mm_s2: $shake_accel_mm_s2, drop_px: $drop_px, rotation_deg: $rotation_deg,
                         on_detection: $on_detection, tighten_step: $tighten_step,
                         max_tightens: $max_tightens, place_drop_px: $place_drop_px,
                         place_on_detection: $place_on_detection, place_tighten_step: $place_tighten_step,
                         place_max_tightens: $place_max_tightens}
      - release: {}
