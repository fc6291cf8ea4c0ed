recipe: typo
tree:
  grip:
    speed: 3
# expect: 4:12 tree/grip: speed: 3 1/s is above the maximum 2 1/s
