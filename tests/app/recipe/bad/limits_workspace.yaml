recipe: typo
limits:
  workspace_min_mm: [0, 0]
tree:
  scripted: {}
# expect: 3:21 limits.workspace_min_mm: expected 3 values in mm, got 2
