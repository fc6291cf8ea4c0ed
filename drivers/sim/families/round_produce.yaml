# Small round fruit and vegetables: cherry tomatoes, grapes, plums, apricots, small potatoes, sprouts.
# Near-spheres on a flat table: they roll when pushed.
name: round_produce
description: Small round fruit and vegetables (cherry tomatoes, grapes, plums, apricots, small potatoes, sprouts); they roll.
variants:
  - label: soft-skinned fruit
    weight: 3
    shape: ellipsoid
    size_mm: {x: [20, 50], y: {of: x, ratio: [0.9, 1.25]}, z: {of: x, ratio: [0.85, 1.0]}}
  - label: firm vegetable
    weight: 1
    shape: ellipsoid
    size_mm: {x: [22, 50], y: {of: x, ratio: [0.9, 1.4]}, z: {of: x, ratio: [0.8, 1.0]}}
    young_pa: rigid
    damage: {max_pad_force_n: [30, 60]}
    appearance:
      colors:
        - palette: [[90, 150, 190], [70, 120, 160], [60, 160, 90], [70, 60, 190], [200, 210, 225]]
density_g_cm3: [0.95, 1.08]
young_pa: [100000, 800000]   # drawn log-uniform
poisson: [0.3, 0.45]
damping: [0.002, 0.004]
yield_strain: [0.08, 0.15]
friction: [0.35, 0.7]        # waxy to matt skins
damage: {max_pad_force_n: [5, 20], max_strain: [0.1, 0.2]}
appearance:
  colors:
    - palette: [[40, 50, 210], [40, 20, 140], [70, 190, 150], [80, 40, 120], [90, 40, 110], [60, 150, 235], [40, 200, 240]]
  texture: {dots: [0.06, 0.12], texels: [24, 36], contrast: [0.15, 0.35]}
placement: {x_mm: [-3, 3], y_mm: [-4, 4], yaw_deg: [-90, 90]}
sources:
  - "Sizes and masses: cherry tomatoes 20-30 mm (~10-15 g), grapes 18-28 mm, apricots and small plums 35-50 mm (~35-60 g); densities of fresh produce ~0.95-1.08 g/cm^3 (typical product data)"
  - "Apparent moduli 0.1-0.8 MPa and bruising above ~5-20 N or ~10-20 % compression: postharvest firmness and compression literature (order of magnitude)"
  - "Potatoes and radishes (~3-6 MPa) are modelled rigid; their pad force limit of 30-60 N is an estimate"
