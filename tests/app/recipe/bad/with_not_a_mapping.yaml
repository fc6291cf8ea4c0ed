recipe: with-five
tree:
  include: subtrees/approach.yaml
  with: 5
# expect: 3:12 tree/include: subtree 'approach' needs parameter 'target' (give it under 'with:')
# expect: 4:9 tree/include: 'with' must be a mapping of subtree parameters, got 5
