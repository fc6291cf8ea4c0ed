recipe: typo
limits:
  max_current_ma: "2 N"
tree:
  scripted: {}
# expect: 3:19 limits.max_current_ma: '2 N' is a force, expected a current in mA
