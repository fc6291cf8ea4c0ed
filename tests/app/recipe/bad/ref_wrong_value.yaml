recipe: typo
params:
  limits_of_grip: {ifg1: 2, ifg4: 7}
tree:
  grip: {thresholds: $limits_of_grip}
# expect: 3:35 tree/grip: thresholds.ifg4: 7 is above the maximum 1 (via $limits_of_grip at bad/ref_wrong_value.yaml:5:22)
