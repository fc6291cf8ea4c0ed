recipe: typo
tree:
  grip: {sped: 0.3}
# expect: 3:10 tree/grip: unknown parameter 'sped' for 'grip' (did you mean 'speed'?)
