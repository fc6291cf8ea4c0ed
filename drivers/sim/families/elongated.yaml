# Elongated items lying along either axis: across the fingers (the hand closes on the side of the
# item) or along the closing axis (it closes on the item's ends).
name: elongated
description: Elongated items (sausages, spring rolls, eclairs, bread sticks, carrots, bars) along either axis.
variants:
  - label: soft, across the fingers
    weight: 3
    shape: cylinder
    axis: y
    size_mm: {x: [18, 35], y: [80, 170], z: {of: x}}
  - label: soft, along the closing axis
    weight: 2
    shape: cylinder
    axis: x
    size_mm: {x: [60, 88], y: [18, 35], z: {of: y}}
  - label: rigid stick, across the fingers
    weight: 2
    shape: capsule
    axis: y
    size_mm: {x: [12, 30], y: [90, 200], z: {of: x}}
    young_pa: rigid
    damage: {max_pad_force_n: [8, 40]}
  - label: rigid stick, along the closing axis
    weight: 1
    shape: capsule
    axis: x
    size_mm: {x: [60, 88], y: [12, 30], z: {of: y}}
    young_pa: rigid
    damage: {max_pad_force_n: [8, 40]}
  - label: cereal or chocolate bar
    weight: 1
    shape: box
    size_mm: {x: [22, 40], y: [80, 140], z: [12, 25]}
    young_pa: rigid
    damage: {max_pad_force_n: [20, 60]}
density_g_cm3: [0.4, 1.05]    # eclairs and bread sticks ~0.4, sausages and carrots ~1.0
young_pa: [50000, 400000]     # drawn log-uniform
poisson: [0.35, 0.45]
damping: [0.002, 0.004]
yield_strain: [0.2, 0.3]
friction: [0.35, 0.7]
damage: {max_pad_force_n: [8, 25], max_strain: [0.25, 0.35]}
appearance:
  colors:
    - hsv: {h: [4, 26], s: [90, 220], v: [100, 225]}   # browned, golden or orange
  texture: {dots: [0.1, 0.16], texels: [32, 44], contrast: [0.3, 0.45]}
placement: {x_mm: [-4, 4], y_mm: [-8, 8], yaw_deg: [-10, 10]}
sources:
  - "Emulsion sausages 0.1-0.3 MPa, filled choux and spring rolls tens of kPa: texture-analysis literature (order of magnitude)"
  - "Lengths and diameters: frankfurters 18-30 mm x 100-170 mm, bread sticks 10-15 mm x 200 mm, carrots, cereal bars 25-35 x 100-130 mm (typical product data)"
  - "Pad force limits are estimates: a bread stick snaps at a few newtons in bending but takes more across its diameter"
