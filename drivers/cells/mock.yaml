# The mock cell: deterministic fakes for unit tests and offline demos (no physics, no rendering).
# Time moves one frame period per camera read, like the simulated cell.
kind: mock
description: Deterministic fake camera, hand and arm.
camera:
  width: 424
  height: 240
  fps: 30
safe_state:
  hand: hold        # hold | open | relax
  current_ma: 150   # current limit while holding (mA)
