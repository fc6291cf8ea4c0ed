recipe: tag
version: !!int 1.5
tree: {scripted: {}}
# expect: 2:10 version: YAML tag !!int does not fit the value '1.5'
