# Toy cake: rigid plastic, 35 g, layered colours (sponge, cream, strawberry): the colour model
# needs several hue clusters. Hard surface: the hand stops when blocked (IfG1) or the passive
# joints push the cake (IfG2); it cannot deform, so IfG3/IfG4 stay low.
# Grip needed: 2 mu N >= m (g + a) -> N >= 0.035 * (9.8 + 5) / (2 * 0.5) = 0.5 N per pad.
recipe: toy_cake
version: 1
description: Rigid layered toy cake, 55 x 60 x 50 mm.
extends: base/visual_grasp.yaml
object: {sim: toy_cake}
limits: {max_grip_force_n: 20}   # rigid plastic (80 N); 0.5 N carries it
params:
  grasp_pose: {z_mm: 25}      # pads at half the 50 mm height
  place_pose: {z_mm: 25}      # the grasp height: set down, not dropped
