recipe: typo
tree:
  parallel:
    children:
      - scripted: {}
# expect: 3:3 tree/parallel: 'parallel' needs 'policy: success_on_all' or 'policy: success_on_one'
