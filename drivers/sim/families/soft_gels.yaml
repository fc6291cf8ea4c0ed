# Very soft gels and doughs: jelly cubes, puddings and panna cotta, mochi and dough pieces.
name: soft_gels
description: Very soft gels and doughs (jelly, pudding, panna cotta, mochi, dough pieces); 1-10 kPa, they fracture at small strain.
variants:
  - label: gel cube
    weight: 2
    shape: box
    size_mm: {x: [30, 55], y: {of: x, ratio: [0.9, 1.3]}, z: [18, 35]}
  - label: pudding or panna cotta (turned out)
    weight: 2
    shape: cylinder
    size_mm: {x: [45, 70], y: {of: x}, z: [22, 40]}
  - label: dough ball or mochi
    weight: 2
    shape: ellipsoid
    size_mm: {x: [35, 60], y: {of: x, ratio: [0.9, 1.15]}, z: [20, 38]}
    friction: [0.5, 0.8]     # floured or sticky dough
density_g_cm3: [1.0, 1.1]    # water-based gels and doughs
young_pa: [1000, 10000]      # drawn log-uniform
poisson: [0.42, 0.48]        # water-saturated gels are nearly incompressible
damping: [0.003, 0.006]
yield_strain: [0.2, 0.35]
friction: [0.3, 0.55]        # wet gel surfaces
damage: {max_pad_force_n: [1, 4], max_strain: [0.25, 0.4]}
appearance:
  colors:
    - palette: [[60, 60, 200], [40, 140, 230], [70, 180, 120], [190, 225, 240], [150, 200, 230], [235, 240, 245]]
  texture: {dots: [0.12, 0.18], texels: [28, 40], contrast: [0.3, 0.45]}
placement: {x_mm: [-4, 4], y_mm: [-4, 4], yaw_deg: [-30, 30]}
sources:
  - "Gelatin and agar gels, custard puddings and panna cotta: Young's moduli of ~1-10 kPa in compression; fracture strains of ~0.3-0.5 (food-gel texture literature, order of magnitude)"
  - "Wheat doughs and mochi: apparent moduli of a few kPa at low strain (dough rheology literature, order of magnitude)"
  - "Pad force limits of 1-4 N and the friction ranges are estimates"
