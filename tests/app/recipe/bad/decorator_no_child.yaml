recipe: typo
tree:
  inverter: {}
# expect: 3:3 tree/inverter: 'inverter' needs 'child:' (exactly one node)
