recipe: typo
tree:
  grip:
    thresholds: {ifg1: 2, ifg5: 1}
# expect: 4:27 tree/grip: thresholds.ifg5: unknown field 'ifg5' (did you mean 'ifg4'?)
