subtree: cycle_b
tree:
  include: cycle_a.yaml
