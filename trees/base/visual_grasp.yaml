# The visual-feedback pick and place every product recipe extends (method A): prepare (background,
# item, colour model), then up to 3 attempts of grasp (regrasp on a retry, close until contact,
# IfG-monitored squeeze) and transport (guarded lift and carry, place), then release and a check that
# the item stands where it was set down.
# A product sets only the parameters that differ from trees/base/food.yaml; every stage parameter
# a product may vary is passed through here, so no product needs a tree of its own.
recipe: visual-grasp-base
version: 1
description: Visual-feedback grasp, guarded transport and place for one food product.
extends: food.yaml
tree:
  sequence:
    memory: true
    children:
      - include: subtrees/prepare.yaml
        with: {grasp_pose: $grasp_pose, open_closure: $preshape_closure}
      - retry:
          attempts: 3
          child:
            sequence:
              memory: true
              children:
                - include: subtrees/grasp.yaml
                  with: {squeeze_thresholds: $squeeze_thresholds, contact_speed: $contact_speed,
                         contact_stall_frames: $contact_stall_frames, contact_stall_closure: $contact_stall_closure,
                         contact_overlap_px: $contact_overlap_px, squeeze_speed: $squeeze_speed,
                         max_travel: $max_travel, rotation_deg: $squeeze_rotation_deg,
                         rotation_from: $squeeze_rotation_from, settle_frames: $squeeze_settle_frames,
                         max_strain: $squeeze_max_strain,
                         max_regrasps: $max_regrasps, centre_first: $centre_first, open_closure: $preshape_closure,
                         max_shift_mm: $regrasp_max_shift_mm, left_behind_mm: $left_behind_mm}
                - include: subtrees/transport.yaml
                  with: {place_pose: $place_pose, carry_height_mm: $carry_height_mm, lift_mm: $lift_mm,
                         lift_off_mm: $lift_off_mm, lift_off_speed_mm_s: $lift_off_speed_mm_s,
                         disturbance: $disturbance, max_accel_mm_s2: $shake_accel_mm_s2,
                         max_speed_mm_s: $shake_speed_mm_s, amplitude_mm: $shake_amplitude_mm,
                         cycles: $shake_cycles, axis: $shake_axis, drop_px: $drop_px, rotation_deg: $rotation_deg,
                         on_detection: $on_detection, tighten_step: $tighten_step, max_tightens: $max_tightens,
                         settle_frames: $guard_settle_frames, place_drop_px: $place_drop_px,
                         place_on_detection: $place_on_detection, place_tighten_step: $place_tighten_step,
                         place_max_tightens: $place_max_tightens, set_down_speed_per_s: $set_down_speed_per_s,
                         set_down_closure: $preshape_closure, touchdown_mm: $touchdown_mm,
                         place_slow_last_mm: $place_slow_last_mm}
      - release: {closure: $preshape_closure}   # no wider than the pre-shape: the fingertips stay off the table
      - verify_place: {}                         # rise a little and look: the item stands where it was set down
