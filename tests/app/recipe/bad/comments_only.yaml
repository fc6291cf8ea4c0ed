# a recipe would go here

# but there is nothing
# expect: 1:1 the file is empty apart from comments: a recipe, base or subtree is a mapping of top-level keys
