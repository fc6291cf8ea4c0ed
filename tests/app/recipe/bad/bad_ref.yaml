recipe: typo
params:
  grip_speed: 0.3
tree:
  grip: {speed: $grip_sped}
# expect: 5:17 tree/grip: unknown parameter reference '$grip_sped' (did you mean 'grip_speed'?) (recipe params: grip_speed)
