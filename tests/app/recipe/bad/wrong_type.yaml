recipe: typo
tree:
  grip: {speed: fast}
# expect: 3:17 tree/grip: speed: expected a number in 1/s, got 'fast'
