recipe: ..
tree: {scripted: {}}
# expect: 1:9 recipe name '..' contains '..' (it names the run folder)
