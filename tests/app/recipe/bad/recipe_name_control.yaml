recipe: "bell\a"
tree: {scripted: {}}
# expect: 1:9 recipe name 'bell\x07' contains a control character (it names the run folder)
