# Potato chip: 2 g, brittle (breaks at ~3 N pad force), curved. Any index must stop the squeeze
# early and the closing must be slow: at 0.03 closure/s a blocked finger adds ~0.4 N per second.
# Its light weight needs almost no grip (N >= 0.002 * 14.8 / 1.0 = 0.03 N). The paper's failure:
# the chip changed posture during the squeeze; watching its turn (8 deg) asks for a regrasp.
recipe: potato_chip
version: 1
description: Light, brittle, curved chip.
extends: base/food.yaml
object: {sim: potato_chip}
limits: {max_current_ma: 300}   # caps the tendon at ~13 N whatever a behaviour asks
params:
  contact_stall_frames: 0     # soft / light: the finger never stalls before damage; vision alone
  contact_overlap_px: 40      # ... with a larger overlap, past the eye-in-hand perspective overlap
  squeeze_speed: 0.03
  max_travel: 0.12
  squeeze_rotation_deg: 8.0
  squeeze_settle_frames: 4   # IfG3 read 0.4-0.7 mm on the chip's first-frame settling (a rigid move)
  squeeze: {ifg1: 0.01, ifg2: 5.0, ifg3: 0.4, ifg4: 0.1}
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
                         max_regrasps: $max_regrasps, settle_frames: $squeeze_settle_frames}
                - include: subtrees/transport.yaml
                  with: {place_pose: $place_pose, lift_mm: $lift_mm, disturbance: $disturbance,
                         max_accel_mm_s2: $shake_accel_mm_s2, drop_px: $drop_px, rotation_deg: $rotation_deg,
                         on_detection: $on_detection, tighten_step: $tighten_step,
                         max_tightens: $max_tightens, place_drop_px: $place_drop_px,
                         place_on_detection: $place_on_detection, place_tighten_step: $place_tighten_step,
                         place_max_tightens: $place_max_tightens}
      - release: {}
