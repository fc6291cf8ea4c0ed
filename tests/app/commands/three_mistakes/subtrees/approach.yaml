subtree: approach
tree:
  move: {to: {x_mm: 250, y_mm: 0, z_mm: 120}, speed_mm_s: "2 m/s"}
