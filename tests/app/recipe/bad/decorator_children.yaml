recipe: typo
tree:
  retry:
    attempts: 2
    children:
      - scripted: {}
# expect: 5:5 tree/retry: unknown parameter 'children' for 'retry' ('retry' decorates exactly one node: use 'child:')
