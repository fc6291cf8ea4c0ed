# Raw or cooked meat and fish portions: chicken breast pieces, fish fillets, meatballs, thick steaks.
name: meat_portions
description: Raw or cooked meat and fish portions (breast pieces, fillets, meatballs, steaks); heavy, wet and soft.
variants:
  - label: fillet or breast piece
    weight: 3
    shape: box
    size_mm: {x: [40, 80], y: [60, 120], z: [15, 30]}
  - label: meatball
    weight: 1
    shape: ellipsoid
    size_mm: {x: [25, 45], y: {of: x, ratio: [0.95, 1.1]}, z: {of: x, ratio: [0.85, 1.0]}}
  - label: thick steak or patty
    weight: 1
    shape: disc
    size_mm: {x: [60, 88], y: {of: x}, z: [18, 30]}
density_g_cm3: [1.0, 1.08]
young_pa: [10000, 120000]     # drawn log-uniform
poisson: [0.4, 0.47]
damping: [0.003, 0.005]
yield_strain: [0.25, 0.4]
friction: [0.2, 0.45]         # wet or fatty surfaces
damage: {max_pad_force_n: [10, 30], max_strain: [0.35, 0.5]}
appearance:
  colors:
    - palette: [[150, 170, 230], [110, 150, 235], [60, 70, 150], [200, 215, 230], [40, 60, 110], [90, 120, 210]]
  texture: {dots: [0.12, 0.18], texels: [32, 44], contrast: [0.3, 0.45]}
placement: {x_mm: [-4, 4], y_mm: [-6, 6], yaw_deg: [-30, 30]}
sources:
  - "Raw meat and fish: apparent compression moduli of ~10-100 kPa, cooked somewhat stiffer (meat and fish texture literature, order of magnitude); density ~1.0-1.08 g/cm^3"
  - "Sizes: chicken breast pieces and fish fillets 40-80 x 60-120 mm, meatballs 25-45 mm, patties and steaks 60-88 mm (typical product data)"
  - "Friction of wet or fatty surfaces 0.2-0.45 and pad force limits are estimates"
