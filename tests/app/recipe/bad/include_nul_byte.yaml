recipe: nul-include
tree:
  include: "subtrees/approach\0.yaml"
# expect: 3:12 tree/include: include path 'subtrees/approach\x00.yaml' contains the control character '\x00'
