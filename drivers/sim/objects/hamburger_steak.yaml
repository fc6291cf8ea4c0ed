# A cooked hamburger steak (patty): soft, heavy for its size, fatty and slippery.
name: hamburger_steak
description: Cooked hamburger steak; soft, heavy and fatty (low friction), slips out easily.
shape: disc
size_mm: [85, 85, 20]
mass_g: 110           # 114 cm^3 x ~0.97 g/cm^3 (cooked ground meat with fat)
appearance:
  colors_bgr: [[35, 60, 105]]
  texture: {dots: 0.15, texels: 40, contrast: 0.45}
young_pa: 60000       # cooked ground-beef patties: apparent moduli ~30-100 kPa in compression (meat texture studies)
poisson: 0.35
damping: 0.003
yield_strain: 0.3
friction: 0.2         # fatty surface (docs/simulation.md §7: mu 0.1-0.2 drops an 80 g patty on a fast lift with a weak grip)
damage: {max_pad_force_n: 20, max_strain: 0.4}
placement: {x_mm: [-3, 3], y_mm: [-5, 5], yaw_deg: [-30, 30]}
sources:
  - "Cooked beef patty compression moduli ~30-100 kPa: meat texture literature (order of magnitude)"
  - "The visual-feedback paper (docs/method.md §8): a fatty hamburger steak slipped out during the lift"
