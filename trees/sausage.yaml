# Sausage: firm skin, slightly elastic (E ~ 0.2 MPa), 47 g, lying across the fingers (24 mm thick).
# The pads cannot reach its mid-height without the fingertips touching the table, so the hand
# grasps as low as it may (the food line's TCP height, 16 mm: tips 1 mm above the table).
# N >= 0.047 * 14.8 / (2 * 0.5) = 0.7 N per pad. The round item rolls between the converging pads,
# which sets the two values below. The squeeze then ends on IfG4 (the pads hide the hand) at ~3.5 N
# per pad, which carries it through the shake and the place; IfG1 does not fire, the fingers keep
# closing into the elastic skin.
recipe: sausage
version: 1
description: Firm skin, slightly elastic; lying across the fingers.
extends: base/visual_grasp.yaml
object: {sim: sausage}
limits: {max_grip_force_n: 10}   # the casing takes 25 N a pad; the grip it needs is ~3.5 N, tightenings add some
params:
  # both fingers meet it at ~0.21 closure, then slow (0.004-0.006 per 3 frames) rather than stop while
  # they push and roll it into place, until it is clamped at ~0.276: with the stall test's default
  # (0.004) the first finger stops at its first touch, the other pushes the item into it and it rolls
  # out between them; at 0.002 a finger counts as stopped only once both clamp it
  contact_stall_closure: 0.002
  # at the squeeze's start the command falls back to the contact closure: the grip relaxes and the
  # sausage, pushed ~1.6 mm up by the pads, drops back onto the table over ~4 frames, a rigid move
  # IfG3 reads as deformation (0.8-0.9 mm) that would end the squeeze with ~1 N per pad; the indices
  # start on the resting item
  squeeze_settle_frames: 6
  # a sausage held off its centre of mass along the pads pivots out of them when lifted, and one off
  # the fingers' midline is rolled by the first finger to touch it: the open hand centres on it
  # (image offset along the closing axis, depth across) before the fingers first close
  centre_first: true
