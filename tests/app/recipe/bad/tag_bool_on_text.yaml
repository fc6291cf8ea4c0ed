recipe: tag
tree: {sequence: {memory: !!bool hello, children: [scripted: {}]}}
# expect: 2:27 tree.sequence.memory: YAML tag !!bool does not fit the value 'hello'
