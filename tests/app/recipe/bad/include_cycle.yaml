recipe: cycle
tree:
  include: subtrees/cycle_a.yaml
# expect: 3:12 tree/cycle_a/cycle_b/include: include cycle: bad/subtrees/cycle_a.yaml -> bad/subtrees/cycle_b.yaml -> bad/subtrees/cycle_a.yaml
