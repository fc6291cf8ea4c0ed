# Fragile baked goods: biscuits, macarons, meringues, crackers. Stiff (modelled rigid: MuJoCo has no
# fracture), light, and broken by a pad force of a few newtons.
name: baked_fragile
description: Fragile baked goods (biscuits, macarons, meringues, crackers); stiff and light, breaking at a few newtons.
variants:
  - label: round biscuit
    weight: 3
    shape: disc
    size_mm: {x: [45, 80], y: {of: x}, z: [8, 18]}
  - label: macaron
    weight: 2
    shape: disc
    size_mm: {x: [35, 50], y: {of: x}, z: [18, 26]}
    appearance:
      colors:
        - palette: [[200, 180, 240], [150, 220, 190], [120, 220, 245], [90, 140, 190], [210, 210, 235]]
  - label: meringue or choux shell
    weight: 1
    shape: ellipsoid
    size_mm: {x: [35, 60], y: {of: x, ratio: [0.9, 1.2]}, z: [25, 45]}
    density_g_cm3: [0.1, 0.25]
  - label: cracker or wafer
    weight: 2
    shape: box
    size_mm: {x: [40, 70], y: [40, 90], z: [6, 15]}
density_g_cm3: [0.35, 0.7]
young_pa: rigid
friction: [0.45, 0.75]      # dry, rough baked surfaces
damage: {max_pad_force_n: [2, 8]}
appearance:
  colors:
    - hsv: {h: [8, 28], s: [70, 200], v: [120, 235]}   # golden to brown crusts
  texture: {dots: [0.1, 0.18], texels: [28, 44], contrast: [0.25, 0.45]}
placement: {x_mm: [-4, 4], y_mm: [-4, 4], yaw_deg: [-30, 30]}
sources:
  - "Breaking forces: texture-analyser tests of biscuits and crackers break them at ~5-30 N in three-point bending; macarons and meringues crush at ~1-5 N; a squeeze across the item by two pads is taken at the low end, 2-8 N (estimate)"
  - "Densities: biscuits and crackers ~0.4-0.7 g/cm^3, meringue ~0.1-0.25 g/cm^3 (typical product data: a 60 x 12 mm biscuit weighs ~15-20 g, a 45 mm macaron ~15 g)"
