recipe: runs/elsewhere
tree: {scripted: {}}
# expect: 1:9 recipe name 'runs/elsewhere' contains a path separator (it names the run folder)
