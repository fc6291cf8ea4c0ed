# Rigid food containers: yoghurt and dessert cups, sealed tubs, drink cups with a lid, cans.
name: rigid_cups
description: Rigid containers and cups (yoghurt, desserts, tubs, cans); heavy for their size and slippery.
variants:
  - label: round cup or can
    weight: 3
    shape: cylinder
    size_mm: {x: [55, 85], y: {of: x}, z: [50, 110]}
  - label: square tub
    weight: 1
    shape: box
    size_mm: {x: [55, 85], y: [55, 110], z: [40, 80]}
density_g_cm3: [0.45, 1.0]   # filled, with headspace: a 125 g yoghurt in a 70 x 65 mm cup is ~0.5, a can ~0.95
young_pa: rigid
friction: [0.25, 0.45]       # polypropylene / PET / lacquered tin on rubber pads, dry to damp with condensation
damage: {max_pad_force_n: [30, 80]}
appearance:
  colors:                    # two bands: the body and the printed label or lid
    - palette: [[235, 235, 235], [215, 225, 230], [40, 40, 190], [60, 170, 230], [60, 150, 60], [35, 35, 35]]
    - hsv: {h: [0, 40], s: [60, 230], v: [120, 240]}
  texture: {dots: [0.04, 0.1], texels: [24, 40], contrast: [0.15, 0.3]}
placement: {x_mm: [-4, 4], y_mm: [-4, 4], yaw_deg: [-30, 30]}
sources:
  - "Sizes and masses: typical retail yoghurt and dessert cups (125-500 g, 55-85 mm across), 400 g food cans (73 x 110 mm); filled densities worked out from those (estimates)"
  - "Friction 0.25-0.45: polymer and lacquered-metal surfaces on rubber, lowered by condensation on chilled packs (order of magnitude, estimate)"
  - "Crush limit 30-80 N: thin-walled filled cups resist side loads of a few tens of newtons before the wall buckles (estimate)"
