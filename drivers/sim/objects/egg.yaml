# A hen's egg lying on its side (long axis along y): rigid, smooth, breaks under a hard squeeze.
name: egg
description: Hen's egg on its side; rigid and smooth, the shell cracks at a few tens of newtons.
shape: ellipsoid
size_mm: [43, 57, 43]  # a large egg: ~43 mm diameter, ~57 mm long
mass_g: 58
appearance:
  colors_bgr: [[170, 200, 225]]
  texture: {dots: 0.08, texels: 32, contrast: 0.15}
friction: 0.35         # smooth shell
damage: {max_pad_force_n: 30}   # quasi-static shell breaking force ~30-40 N (eggshell quality studies)
placement: {x_mm: [-3, 3], y_mm: [-4, 4], yaw_deg: [-10, 10]}
sources:
  - "Eggshell breaking force 30-45 N in quasi-static compression (poultry science literature on shell strength)"
  - "Large egg: 57 x 43 mm, 58 g"
