# Flat thin items lying flat on the table: crackers, chocolate bars, cookies, sliced cheese or ham
# stacks. Low: the fingertips must reach under their upper edge.
name: flat_thin
description: Flat thin items (crackers, chocolate bars, cookies, sliced cheese and ham stacks); low on the table.
variants:
  - label: rigid sheet
    weight: 2
    shape: box
    size_mm: {x: [40, 80], y: [50, 120], z: [5, 10]}
    young_pa: rigid
    damage: {max_pad_force_n: [5, 30]}
  - label: rigid disc
    weight: 1
    shape: disc
    size_mm: {x: [45, 85], y: {of: x}, z: [5, 10]}
    young_pa: rigid
    damage: {max_pad_force_n: [4, 15]}
  - label: soft slice stack
    weight: 2
    shape: box
    size_mm: {x: [50, 85], y: [50, 100], z: [8, 16]}
density_g_cm3: [0.5, 1.1]     # crackers ~0.5, chocolate ~1.2 (bars with air ~1.0), cheese and ham ~1.05
young_pa: [50000, 300000]     # drawn log-uniform (slices stacked: cheese, ham)
poisson: [0.35, 0.45]
damping: [0.002, 0.004]
yield_strain: [0.25, 0.4]
friction: [0.3, 0.6]
damage: {max_pad_force_n: [10, 30], max_strain: [0.3, 0.45]}
appearance:
  colors:
    - palette: [[60, 200, 240], [80, 150, 200], [40, 60, 110], [150, 160, 230], [170, 210, 235], [30, 45, 70]]
  texture: {dots: [0.08, 0.14], texels: [28, 40], contrast: [0.2, 0.4]}
placement: {x_mm: [-4, 4], y_mm: [-4, 4], yaw_deg: [-20, 20]}
sources:
  - "Sizes: crackers and chocolate bars 5-10 mm thick, cookies 45-85 mm across, sliced cheese or ham stacks 8-16 mm (typical product data)"
  - "Stacked slices: apparent moduli of 50-300 kPa (cheese and cooked ham texture literature, order of magnitude); crackers break at ~5-30 N, thin cookies at less (estimates)"
