# Grasp: (on a retry) regrasp, then close until each finger touches and squeeze until an IfG
# index says the grasp is complete. Include it inside a `retry` so a failed attempt is redone.
subtree: grasp
version: 1
description: Regrasp when retried, close until contact, IfG-monitored squeeze.
params:
  thresholds: {ifg1: 0.1, ifg2: 4.0, ifg3: 0.25, ifg4: 0.08}
  contact_speed: 0.3
  contact_stall_frames: 3
  contact_overlap_px: 12
  squeeze_speed: 0.12
  max_travel: 0.3
  rotation_deg: 0.0           # object turn during the squeeze that asks for a regrasp (0: off)
  max_regrasps: 2
  settle_frames: 0            # frames after contact before the indices start (the item settles)
tree:
  sequence:
    memory: true
    children:
      - regrasp: {max_regrasps: $max_regrasps}
      - close_until_contact: {speed: $contact_speed, stall_frames: $contact_stall_frames,
                              overlap_px: $contact_overlap_px}
      - squeeze: {thresholds: $thresholds, speed: $squeeze_speed, max_travel: $max_travel,
                  rotation_deg: $rotation_deg, settle_frames: $settle_frames}
