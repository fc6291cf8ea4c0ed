recipe: typo
perception:
  depth_max_mm: 50
tree:
  scripted: {}
# expect: 3:17 perception.depth_max_mm: 50 mm must exceed depth_min_mm 70 mm
