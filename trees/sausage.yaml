# Sausage: firm skin, slightly elastic (E ~ 0.2 MPa), 47 g, lying across the fingers (24 mm thick).
# The pads cannot reach its mid-height without the fingertips touching the table, so the hand
# grasps as low as it may (TCP 16 mm: tips 1 mm above the table). N >= 0.047 * 14.8 / (2 * 0.5)
# = 0.7 N per pad. The round item rolls between the converging pads, which shapes two settings
# (measured with `vfgrasp bench recipes --recipes sausage --seeds 10 --keep DIR` and the sim's
# ground truth per frame; base settings: 4/10 carried):
# - contact: both fingers meet it at ~0.21 closure and then slow, not stop, while they push and
#   roll it into place (0.004-0.006 closure per 3 frames, pad force rising 0.3 -> 3.7 N) until it
#   is clamped at ~0.276 (<= 0.001 per 3 frames, ~4.6 N per pad). The base stall test (0.004)
#   sits on that slow-down: on a sausage 1.3 mm off centre (seed 1) it stopped the first finger
#   at its first touch (0.221), the other pushed the item into it, the stopped compliant finger
#   gave way (0.22 -> 0.17) and the sausage rolled out between the fingers (3 attempts, "no
#   contact"). 0.002 counts a finger as stopped only once the item is clamped by both.
# - squeeze: at its start the command falls back to the contact closure, so the grip relaxes
#   (~4.6 -> ~1.6 N per pad) and the sausage, pushed ~1.6 mm up by the pads, drops back onto the
#   table over ~4 frames (the force settles over ~7). IfG3 read 0.78-0.89 mm on that rigid move
#   and ended the squeeze on its 3rd frame, leaving ~1.05 N per pad for the carry: the sausage
#   slid down and out along its axis (y, the carry's direction) when the arm stopped above the
#   place (seeds 2, 3, 4, 9: +41..54 px; seed 7 not carried by ground truth). 6 settle frames
#   start the indices on the resting item (IfG3 then <= 0.32 mm, seeds 0-9); the squeeze goes on
#   until IfG4 reaches 0.15 (the pads hide the hand) at ~3.5 N per pad (median in the carry), which
#   holds it through the shake and the place (slip <= 2.0 mm; 20/20 seeds carried, peak 4.8 N
#   against its 25 N limit, at the contact clamp). IfG1 did not fire in those runs: the fingers
#   keep closing into the elastic skin. The squeeze now lasts ~2.2 s (run: ~9.8 s of cell time).
recipe: sausage
version: 1
description: Firm skin, slightly elastic; lying across the fingers.
extends: base/food.yaml
object: {sim: sausage}
params:
  contact_stall_closure: 0.002   # a finger is stopped only once the item is clamped (see above)
  squeeze_settle_frames: 6       # the sausage drops back onto the table as the grip relaxes (see above)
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
