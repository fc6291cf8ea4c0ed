# Prepare: open the hand at the grasp pose, capture the empty scene, ask for an item and learn
# its colours. The hand stays in one pose from the background to the detection (the method's rule).
subtree: prepare
version: 1
description: Background, item, object colour model.
params:
  grasp_pose: null            # required: where the hand waits and grasps
  open_closure: null          # how far the fingers open while waiting (null: fully)
  approach_speed_mm_s: 150
  background_frames: 5
tree:
  sequence:
    memory: true
    children:
      - release: {closure: $open_closure}
      - move: {to: $grasp_pose, speed_mm_s: $approach_speed_mm_s}
      - capture_background: {frames: $background_frames}
      - wait_for_object: {}
      - detect_object: {}
