recipe: with
tree:
  include: subtrees/approach.yaml
  with: {target: {x_mm: 1, y_mm: 2, z_mm: 3}, sped: 0.3}
# expect: 4:47 tree/include: subtree 'approach' has no parameter 'sped' (did you mean 'speed'?) (its parameters: speed, target)
