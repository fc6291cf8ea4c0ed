subtree: approach
params:
  speed: 0.25
  target: null
tree:
  sequence:
    memory: true
    children:
      - go: {to: $target}
      - grip: {speed: $speed}
