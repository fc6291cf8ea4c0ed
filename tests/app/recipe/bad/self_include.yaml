recipe: self
tree:
  include: self_include.yaml
# expect: 3:12 tree/include: include cycle: bad/self_include.yaml -> bad/self_include.yaml
