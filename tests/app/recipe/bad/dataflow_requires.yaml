recipe: flow
tree:
  sequence:
    memory: true
    children:
      - capture: {}
      - watch: {}
# expect: 7:9 tree/sequence[1]/watch: reads /contact, which perception only provides once /object/model is written upstream (no node in the tree writes it)
