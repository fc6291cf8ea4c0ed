recipe: typo
limts: {max_closure: 0.8}
tree:
  scripted: {}
# expect: 2:1 unknown top-level key 'limts' (did you mean 'limits'?)
