# The paper's toy cupcake: a rigid cylinder, paper cup below and pink frosting on top.
name: toy_cupcake
description: Toy cupcake (rigid); brown cup and pink frosting.
shape: cylinder
size_mm: [55, 55, 50]
mass_g: 30
appearance:
  colors_bgr: [[60, 105, 160], [175, 120, 235]]   # cup, frosting
  texture: {dots: 0.1, texels: 32, contrast: 0.3}
friction: 0.45
damage: {max_pad_force_n: 80}
placement: {x_mm: [-4, 4], y_mm: [-4, 4], yaw_deg: [-10, 10]}
sources:
  - "The visual-feedback paper (docs/method.md §8): toy cupcake held without the fingers conforming; one trial nearly dropped"
