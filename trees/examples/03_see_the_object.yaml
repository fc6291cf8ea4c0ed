# The method's first step: a background of the empty scene, then the item, then its colour model.
# Behaviours share data through typed blackboard keys; the loader checks that every key a
# behaviour reads (detect_object reads /scene/background) is written upstream on every path.
#   vfgrasp behaviours        # what each stage reads, writes and takes
recipe: example-see
version: 1
description: Capture the background, ask for an item, detect it and learn its colours.
object: {sim: sausage}         # what the simulated cell places when asked for an item
tree:
  sequence:
    memory: true
    children:
      - release: {}
      - move: {to: {x_mm: 300, y_mm: 0, z_mm: 22}}
      - capture_background: {frames: 5}
      - wait_for_object: {timeout_s: 5}
      - detect_object: {}
