# A curved potato chip. Rigid: MuJoCo has no fracture, so breakage is a pad-force threshold.
name: potato_chip
description: Curved potato chip; light, brittle, breaks under a small force.
shape: thin_shell      # rigid: the chip's curved envelope (a flattened ellipsoid)
size_mm: [45, 55, 22]  # envelope of a curved (saddle) chip resting on its rim
mass_g: 2
appearance:
  colors_bgr: [[90, 190, 230]]
  texture: {dots: 0.12, texels: 32, contrast: 0.35}
friction: 0.5
damage: {max_pad_force_n: 3}   # potato chips fracture at ~1-5 N (snap / puncture tests of crisps)
placement: {x_mm: [-3, 3], y_mm: [-4, 4], yaw_deg: [-20, 20]}
sources:
  - "Crisp fracture forces of ~1-5 N in bending and puncture tests (crispness literature)"
  - "The visual-feedback paper (docs/method.md §8): chip changed posture during the squeeze in 1 of 5 trials"
