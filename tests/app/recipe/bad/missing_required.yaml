recipe: typo
tree:
  go: {}
# expect: 3:3 tree/go: missing required parameter 'to' for 'go' (target pose)
