recipe: tag
tree: {scripted: {script: !!float abc}}
# expect: 2:27 tree.scripted.script: YAML tag !!float does not fit the value 'abc'
