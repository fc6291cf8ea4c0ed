recipe: flow
tree:
  sequence:
    memory: true
    children:
      - detect: {}
      - capture: {}
# expect: 6:9 tree/sequence[0]/detect: reads /scene/background, which is not written upstream on every path (written by tree/sequence[1]/capture, not before this node on every path)
