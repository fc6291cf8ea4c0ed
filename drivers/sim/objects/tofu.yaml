# A cube of silken (soft) tofu: very soft, wet, breaks easily.
name: tofu
description: Silken tofu cube; very soft, wet and slippery, cracks under small strain.
shape: box
size_mm: [50, 50, 35]
mass_g: 92            # 87.5 cm^3 x 1.05 g/cm^3
appearance:
  colors_bgr: [[205, 228, 236]]
  texture: {dots: 0.14, texels: 36, contrast: 0.35}
young_pa: 15000       # silken tofu: E ~ 5-30 kPa in uniaxial compression (soybean-curd texture studies)
poisson: 0.45         # a water-saturated gel
damping: 0.003
yield_strain: 0.2     # fracture strain of soft tofu ~ 0.2-0.4 (compression to failure)
friction: 0.3         # wet surface
damage: {max_pad_force_n: 6, max_strain: 0.25}
placement: {x_mm: [-4, 4], y_mm: [-4, 4], yaw_deg: [-10, 10]}
sources:
  - "Soft/silken tofu Young's modulus 5-30 kPa, fracture strain 0.2-0.4: food-texture compression studies of soybean curd (order of magnitude)"
  - "Density of tofu ~1.05 g/cm^3"
