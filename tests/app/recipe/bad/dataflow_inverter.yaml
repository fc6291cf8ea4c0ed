recipe: flow
tree:
  sequence:
    memory: true
    children:
      - inverter:
          child: {capture: {}}
      - detect: {}
# expect: 8:9 tree/sequence[1]/detect: reads /scene/background, which is not written upstream on every path (written by tree/sequence[0]/inverter/capture, not before this node on every path)
