# A sequence runs its children in order and fails at the first failure. `memory: true` resumes at
# the running child on the next tick (the usual choice for a procedure); `memory: false` re-ticks
# from the first child every tick (reactive guards).
recipe: example-sequence
version: 1
description: Open the hand, move the arm down and back up.
tree:
  sequence:
    memory: true
    children:
      - release: {}                                        # open the fingers
      - move: {to: {x_mm: 300, y_mm: 0, z_mm: 80}, speed_mm_s: 150}
      - move: {to: {x_mm: 300, y_mm: 0, z_mm: 150}}         # unset parameters take their defaults
