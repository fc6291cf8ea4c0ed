# Grasping with visual feedback: close until each finger touches, then squeeze until one of the
# four grasp indices (IfG1-4) says the grasp is complete. `params:` holds named values that nodes
# refer to with `$name`; limits are enforced below the tree whatever a behaviour asks.
recipe: example-grasp
version: 1
description: Detect, close until contact, squeeze, lift a little and put it back.
object: {sim: sausage}
limits: {max_closure: 0.95, max_current_ma: 600}
params:
  grasp_pose: {x_mm: 300, y_mm: 0, z_mm: 22}
  squeeze_thresholds: {ifg1: 0.08, ifg2: 4.0, ifg3: 0.6, ifg4: 0.10}
tree:
  sequence:
    memory: true
    children:
      - release: {}
      - move: {to: $grasp_pose}
      - capture_background: {}
      - wait_for_object: {}
      - detect_object: {}
      - close_until_contact: {speed: 0.3}
      - squeeze: {thresholds: $squeeze_thresholds}
      - lift: {lift_mm: 30}
      - place: {to: $grasp_pose}
      - release: {}
