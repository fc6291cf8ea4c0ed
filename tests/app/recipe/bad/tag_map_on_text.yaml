recipe: tag
limits: !!map abc
tree: {scripted: {}}
# expect: 2:9 limits: YAML tag !!map does not fit the value 'abc'
