# A sweep spec (docs/sweeps.md): how the cream puff recipe's IfG3 threshold and squeeze speed trade
# carrying against damage, on the catalogue's cream puff and on two choux-like items drawn from the
# baked_fragile family, three randomised placements each.
#   vfgrasp sweep docs/sweep_cream_puff.yaml --summary --plot sweeps/cream_puff.png
# 3 thresholds x 4 speeds x 3 items x 3 seeds = 108 cases (about 15 min on 2 workers); run the same
# command again after a stop to finish the cases not yet in sweeps/cream-puff-squeeze/results.jsonl.
sweep: cream-puff-squeeze
description: IfG3 threshold against squeeze speed on the cream puff and two baked_fragile items.
recipe: cream_puff                      # trees/cream_puff.yaml (or a path relative to this file)
params:
  squeeze_thresholds.ifg3: {grid: [0.3 mm, 0.45 mm, 0.6 mm]}
  squeeze_speed: {random: [0.02, 0.06]}  # closure per second, drawn 4 times
samples: 4
sample_seed: 0
items:
  - cream_puff
  - {family: baked_fragile, count: 2, seed: 0}
seeds: 3
