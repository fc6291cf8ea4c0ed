recipe: flow
tree:
  sequence:
    memory: true
    children:
      - selector:
          memory: true
          children:
            - capture: {}
            - scripted: {}
      - detect: {}
# expect: 11:9 tree/sequence[1]/detect: reads /scene/background, which is not written upstream on every path (written by tree/sequence[0]/selector[0]/capture, not before this node on every path)
