recipe: unused-unlike
params:
  grip_speed: 0.3
  grip_mode: firm
tree:
  grip: {speed: $grip_speed, mode: firm}
# expect: 4:3 params.grip_mode: not used by the tree
