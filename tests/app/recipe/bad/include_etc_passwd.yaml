recipe: escape
tree:
  include: /etc/passwd
# expect: 3:12 tree/include: include path '/etc/passwd' is absolute: give a path relative to the recipe (inside the recipe roots bad/ and {trees}/)
