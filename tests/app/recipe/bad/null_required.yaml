recipe: null-required
params:
  spot: null
tree:
  go: {to: $spot}
# expect: 5:12 tree/go: missing required parameter 'to' for 'go' ($spot is null at bad/null_required.yaml:3:9)
