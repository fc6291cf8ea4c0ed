# Wrapped or boxed items: cartons, boxed cakes, butter blocks, film-wrapped sandwiches and buns.
name: wrapped_boxed
description: Wrapped or boxed items (cartons, boxed cakes, butter blocks, film-wrapped sandwiches and buns); printed packaging.
variants:
  - label: carton
    weight: 3
    shape: box
    size_mm: {x: [40, 85], y: [50, 140], z: [25, 80]}
    appearance:
      colors:
        - palette: [[240, 240, 240], [40, 40, 200], [50, 190, 240], [50, 130, 50], [30, 30, 30], [60, 100, 150]]
        - palette: [[240, 240, 240], [40, 40, 200], [50, 190, 240], [30, 30, 30]]
        - palette: [[240, 240, 240], [50, 130, 50], [60, 100, 150], [160, 120, 220]]
  - label: film-wrapped soft item
    weight: 2
    shape: box
    size_mm: {x: [45, 85], y: [60, 130], z: [30, 60]}
    young_pa: [30000, 200000]
    poisson: [0.25, 0.4]
    damping: [0.002, 0.004]
    yield_strain: [0.2, 0.35]
    friction: [0.25, 0.45]    # plastic film
    damage: {max_pad_force_n: [8, 25], max_strain: [0.25, 0.4]}
    density_g_cm3: [0.3, 0.6]
density_g_cm3: [0.3, 1.0]     # a boxed cake ~0.3, a butter block ~0.95
young_pa: rigid
friction: [0.35, 0.6]         # printed cardboard
damage: {max_pad_force_n: [20, 60]}
appearance:
  colors:
    - palette: [[240, 240, 240], [200, 225, 240], [60, 180, 230], [90, 160, 200]]
    - palette: [[40, 40, 200], [50, 130, 50], [30, 30, 30]]
  texture: {dots: [0.06, 0.12], texels: [24, 40], contrast: [0.2, 0.35]}
placement: {x_mm: [-4, 4], y_mm: [-5, 5], yaw_deg: [-20, 20]}
sources:
  - "Carton sizes and masses: 250 g butter blocks (~65 x 120 x 35 mm), boxed cakes and biscuit cartons (typical product data); densities worked out from those"
  - "Cardboard and film friction on rubber 0.25-0.6, carton side-crush limits of 20-60 N and wrapped-sandwich moduli of 30-200 kPa are estimates"
