recipe: typo
perception:
  diff_threshold_grey: 300
tree:
  scripted: {}
# expect: 3:24 perception.diff_threshold_grey: 300 is above the maximum 255
