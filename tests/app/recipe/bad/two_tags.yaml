recipe: typo
tree:
  sequence:
    memory: true
    children:
      - grip:
        speed: 0.3
# expect: 6:9 tree/sequence[0]: a node must have exactly one tag, got 'grip', 'speed' (are the parameters indented under the tag?)
