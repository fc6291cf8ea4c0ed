subtree: cycle_a
tree:
  include: cycle_b.yaml
