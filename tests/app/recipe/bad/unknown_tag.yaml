recipe: typo
tree:
  sequence:
    memory: true
    children:
      - grpi: {}
# expect: 6:9 tree/sequence[0]/grpi: unknown behaviour 'grpi' (did you mean 'grip'?)
