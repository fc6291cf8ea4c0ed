# Grasp: (on a retry) regrasp, then close until each finger touches and squeeze until an IfG
# index says the grasp is complete. Include it inside a `retry` so a failed attempt is redone.
# No parameter has a value of its own: the recipe gives them (`with:`); one left unset, or given
# null, keeps the stage's declared default.
subtree: grasp
version: 1
description: Regrasp when retried, close until contact, IfG-monitored squeeze.
params:
  squeeze_thresholds: null    # the squeeze's IfG1-4 thresholds
  contact_speed: null
  contact_stall_frames: null
  contact_stall_closure: null
  contact_overlap_px: null
  squeeze_speed: null
  max_travel: null
  rotation_deg: null          # an object turn while closing or squeezing that asks for a regrasp (0: off)
  rotation_from: null         # how the squeeze measures that turn
  max_strain: null            # the squeeze holds where the item's compression since contact reaches this
  settle_frames: null         # frames after contact before the squeeze's indices start (the item settles)
  max_regrasps: null
  centre_first: null          # centre the open hand on the item before the first close too
  open_closure: null          # how far a regrasp opens the fingers
  max_shift_mm: null          # the regrasp's largest re-centring move
  left_behind_mm: null        # an item lost in the lift that never rose this far is regrasped
tree:
  sequence:
    memory: true
    children:
      - regrasp: {max_regrasps: $max_regrasps, open_closure: $open_closure, max_shift_mm: $max_shift_mm,
                  left_behind_mm: $left_behind_mm, centre_first: $centre_first}
      - close_until_contact: {speed: $contact_speed, stall_frames: $contact_stall_frames,
                              stall_closure: $contact_stall_closure, overlap_px: $contact_overlap_px,
                              rotation_deg: $rotation_deg}
      - squeeze: {thresholds: $squeeze_thresholds, speed: $squeeze_speed, max_travel: $max_travel,
                  rotation_deg: $rotation_deg, rotation_from: $rotation_from, settle_frames: $settle_frames,
                  max_strain: $max_strain}
