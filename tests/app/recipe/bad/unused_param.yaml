recipe: unused
params:
  squeeze: {ifg3: 0.5}
  squeeze_speed: 0.3
  squeeze_thresholds: {ifg1: 1.0, ifg2: 5.0, ifg3: 0.6, ifg4: 0.1}
tree:
  grip: {speed: $squeeze_speed, thresholds: $squeeze_thresholds}
# expect: 3:3 params.squeeze: not used by the tree (did you mean 'squeeze_thresholds'?)
