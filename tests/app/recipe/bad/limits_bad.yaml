recipe: typo
limits:
  max_closure: 1.5
tree:
  scripted: {}
# expect: 3:16 limits.max_closure: 1.5 is above the maximum 1
