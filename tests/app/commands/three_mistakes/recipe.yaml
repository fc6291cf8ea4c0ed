recipe: three_mistakes
limits: {max_current_ma: "350 mA", max_closure: 1.2}
tree:
  sequence:
    memory: true
    children:
      - include: subtrees/approach.yaml
      - wiat: {duration_s: 1}
