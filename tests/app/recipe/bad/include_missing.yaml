recipe: missing
tree:
  include: subtrees/nope.yaml
# expect: 3:12 tree/include: include file 'subtrees/nope.yaml' not found (looked in bad/ and {trees}/)
