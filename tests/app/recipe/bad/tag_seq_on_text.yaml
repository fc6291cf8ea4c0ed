recipe: tag
tree: {sequence: {memory: true, children: !!seq abc}}
# expect: 2:43 tree.sequence.children: YAML tag !!seq does not fit the value 'abc'
