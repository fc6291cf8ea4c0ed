# A complete recipe the short way: `extends:` takes the defaults and limits of trees/base/food.yaml
# (deep merge; override only what differs), and `retry` re-runs a failed grasp: its `regrasp` child
# does nothing on the first run and, on a retry, opens, looks again and re-centres the approach.
recipe: example-retry
version: 1
description: Base defaults, a bounded regrasp loop, a lift with drop and rotation guards.
extends: base/food.yaml
object: {sim: sausage}
params:
  squeeze: {ifg3: 0.5}           # only this threshold differs from the base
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
                  with: {thresholds: $squeeze}
                - lift: {lift_mm: 40, drop_px: $drop_px, rotation_deg: $rotation_deg}
      - place: {to: $place_pose}
      - release: {}
