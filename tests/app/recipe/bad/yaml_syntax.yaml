recipe: syntax
tree: {sequence: {memory: true, children: [
# expect: 4:1 YAML syntax error: while parsing a flow node expected the node content, but found '<stream end>'
