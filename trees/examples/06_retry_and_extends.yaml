# A complete recipe the short way: `extends:` takes the defaults and limits of trees/base/food.yaml
# (deep merge; override only what differs), and `retry` re-runs a failed grasp: its `regrasp` child
# does nothing on the first run and, on a retry, opens, looks again and re-centres the approach.
recipe: example-retry
version: 1
description: Base defaults, a bounded regrasp loop, a lift with drop and rotation guards.
extends: base/food.yaml
object: {sim: sausage}
params:
  squeeze_thresholds: {ifg3: 0.5}   # only this threshold differs from the base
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
                - include: subtrees/grasp.yaml     # what `with:` leaves out keeps the stages' defaults
                  with: {squeeze_thresholds: $squeeze_thresholds, contact_speed: $contact_speed,
                         contact_overlap_px: $contact_overlap_px, squeeze_speed: 0.12, max_travel: $max_travel}
                - lift: {lift_mm: 40, drop_px: $drop_px, rotation_deg: $rotation_deg}
      - place: {to: $place_pose}
      - release: {}
