recipe: typo
tree:
  selector:
    memory: false
    children: []
# expect: 5:15 tree/selector: 'selector' needs at least one child
