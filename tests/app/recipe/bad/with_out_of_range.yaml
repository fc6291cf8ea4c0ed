recipe: with
tree:
  include: subtrees/approach.yaml
  with: {target: {x_mm: 1, y_mm: 2, z_mm: 3}, speed: 9}
# expect: 4:54 tree/approach/sequence[1]/grip: speed: 9 1/s is above the maximum 2 1/s (via $speed at bad/subtrees/approach.yaml:10:23)
