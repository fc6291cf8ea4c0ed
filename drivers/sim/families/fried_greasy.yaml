# Fried or greasy pieces: nuggets, karaage, croquettes, fish fillets, hash browns. Oily surfaces slip.
name: fried_greasy
description: Fried or greasy pieces (nuggets, karaage, croquettes, fried fillets, hash browns); slippery, friction 0.2-0.3.
variants:
  - label: nugget or karaage
    weight: 3
    shape: ellipsoid
    size_mm: {x: [30, 55], y: {of: x, ratio: [1.0, 1.5]}, z: [18, 32]}
  - label: croquette
    weight: 2
    shape: cylinder
    axis: y
    size_mm: {x: [28, 40], y: [55, 90], z: {of: x}}
  - label: fried fillet or hash brown
    weight: 2
    shape: box
    size_mm: {x: [45, 80], y: [50, 100], z: [12, 25]}
density_g_cm3: [0.75, 1.05]   # breaded and fried: air in the crust
young_pa: [30000, 200000]     # drawn log-uniform
poisson: [0.3, 0.42]
damping: [0.002, 0.004]
yield_strain: [0.2, 0.35]
friction: [0.2, 0.3]          # oily surfaces
damage: {max_pad_force_n: [8, 20], max_strain: [0.3, 0.45]}
appearance:
  colors:
    - hsv: {h: [8, 24], s: [110, 220], v: [90, 210]}   # golden to dark fried crusts
  texture: {dots: [0.14, 0.2], texels: [28, 44], contrast: [0.3, 0.5]}
placement: {x_mm: [-4, 4], y_mm: [-5, 5], yaw_deg: [-30, 30]}
sources:
  - "Friction 0.2-0.3: oily fried surfaces on rubber; the paper's fatty hamburger steak slipped out of the hand (shared/reference/method.md); values are estimates"
  - "Apparent moduli 30-200 kPa for fried chicken and croquettes in compression (meat and fried-food texture literature, order of magnitude)"
  - "Sizes and masses: nuggets 15-25 g, croquettes 60-90 mm, fillets and hash browns 50-100 mm (typical product data)"
