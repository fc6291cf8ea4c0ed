# A choux-pastry cream puff: a very soft, light shell filled with cream.
name: cream_puff
description: Cream puff; very soft, light, crushes permanently.
shape: ellipsoid
size_mm: [60, 60, 42]
mass_g: 30
appearance:
  colors_bgr: [[80, 160, 215]]   # golden-brown baked choux
  texture: {dots: 0.14, texels: 36, contrast: 0.45}
young_pa: 8000        # baked choux / sponge-like foods: apparent moduli of a few kPa to ~20 kPa (estimate)
poisson: 0.2          # porous: compressible
damping: 0.003
yield_strain: 0.15    # the shell cracks and stays squashed
friction: 0.6
damage: {max_pad_force_n: 4, max_strain: 0.3}
placement: {x_mm: [-4, 4], y_mm: [-4, 4], yaw_deg: [-20, 20]}
sources:
  - "Porous bakery products: compression moduli of a few kPa (bread crumb ~2-10 kPa); choux assumed similar"
  - "The visual-feedback paper (docs/method.md §8): cream puff grasped 5/5, no visible damage"
