# Subtrees: `include:` inserts a subtree file (paths are relative to trees/), `with:` sets its
# parameters. A subtree declares its parameters and refers to them as `$name`; one declared null has
# no value of its own: left out of `with:`, each stage keeps its declared default, and a stage that
# has none (the move's `to`) makes it required.
#   vfgrasp explain trees/examples/05_include.yaml   # where every value came from
recipe: example-include
version: 1
description: The preparation as a subtree, then one grasp attempt.
object: {sim: sausage}
params:
  grasp_pose: {x_mm: 300, y_mm: 0, z_mm: 22}
  squeeze_thresholds: {ifg1: 2.0, ifg2: 6.0, ifg3: 0.8, ifg4: 0.15}   # when the squeeze stops: see base/food.yaml
tree:
  sequence:
    memory: true
    children:
      - include: subtrees/prepare.yaml
        with: {grasp_pose: $grasp_pose}
      - close_until_contact: {}
      - squeeze: {thresholds: $squeeze_thresholds}
      - release: {}
