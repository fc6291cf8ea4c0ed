recipe: loop
extends: extends_cycle_base.yaml.txt
tree:
  scripted: {}
# expect: 1:10 extends cycle: bad/extends_cycle.yaml -> bad/extends_cycle_base.yaml.txt -> bad/extends_cycle.yaml
