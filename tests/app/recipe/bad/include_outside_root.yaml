recipe: escape
tree:
  include: ../../x.yaml
# expect: 3:12 tree/include: include path '../../x.yaml' is outside the recipe roots bad/ and {trees}/ (includes and extends must stay inside them)
