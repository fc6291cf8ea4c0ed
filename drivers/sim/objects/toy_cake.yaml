# The paper's toy cake: a rigid plastic slice in three coloured layers.
name: toy_cake
description: Toy cake (rigid plastic); sponge, cream and strawberry layers.
shape: box
size_mm: [55, 60, 50]
mass_g: 35
appearance:
  colors_bgr: [[90, 175, 225], [225, 235, 242], [50, 45, 205]]   # sponge, cream, strawberry top
  texture: {dots: 0.1, texels: 32, contrast: 0.3}
friction: 0.5          # smooth plastic on rubber
damage: {max_pad_force_n: 80}
placement: {x_mm: [-4, 4], y_mm: [-4, 4], yaw_deg: [-10, 10]}
sources:
  - "The visual-feedback paper (docs/method.md §8): toy cake grasped 5/5; multi-coloured objects need a multi-hue range"
