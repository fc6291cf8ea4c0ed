recipe: typo
tree:
  grip: {wait_s: "5 mm"}
# expect: 3:18 tree/grip: wait_s: '5 mm' is a length, expected a time in s
