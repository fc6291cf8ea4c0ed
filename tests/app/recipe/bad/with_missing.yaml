recipe: with
tree:
  include: subtrees/approach.yaml
  with: {speed: 0.3}
# expect: 4:9 tree/include: subtree 'approach' needs parameter 'target' (give it under 'with:')
