# Toy cupcake: rigid, 30 g, brown cup and pink frosting (two hue clusters). Hard surface: IfG1 /
# IfG2 end the squeeze. The paper saw one near-drop (fingers did not conform to the cup's taper):
# the drop guard's tightening is the answer. N >= 0.03 * 14.8 / (2 * 0.45) = 0.5 N per pad.
recipe: toy_cupcake
version: 1
description: Rigid two-colour toy cupcake, 55 mm across, 50 mm high.
extends: base/visual_grasp.yaml
object: {sim: toy_cupcake}
limits: {max_grip_force_n: 20}   # rigid plastic (80 N); 0.5 N carries it
params:
  grasp_pose: {z_mm: 25}      # pads at half the 50 mm height
  place_pose: {z_mm: 25}      # the grasp height: set down, not dropped
