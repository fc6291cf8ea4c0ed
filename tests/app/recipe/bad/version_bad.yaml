recipe: typo
version: 2
tree:
  scripted: {}
# expect: 2:10 unsupported recipe version 2 (this vfgrasp-bt reads version 1)
