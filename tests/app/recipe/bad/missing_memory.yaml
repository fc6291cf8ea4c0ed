recipe: typo
tree:
  sequence:
    children:
      - scripted: {}
# expect: 3:3 tree/sequence: 'sequence' needs an explicit 'memory: true' (resume at the running child) or 'memory: false' (re-tick from the first child every tick)
