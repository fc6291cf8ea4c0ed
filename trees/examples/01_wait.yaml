# The smallest recipe: one behaviour. A node is a one-key mapping `tag: parameters`.
# Every tree also gets two implicit first children from the runner: `sense` (camera frame and
# device states onto the blackboard) and `perceive` (hand, object and contact from the frame).
#   vfgrasp run trees/examples/01_wait.yaml
recipe: example-wait
version: 1
description: Wait half a second on the cell clock, then succeed.
tree:
  wait: {duration_s: 500 ms}    # values may carry units; they are converted to the declared unit
