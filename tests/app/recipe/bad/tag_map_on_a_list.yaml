recipe: tag
params: !!map [a, b]
tree: {scripted: {}}
# expect: 2:9 params: YAML tag !!map does not fit a list
