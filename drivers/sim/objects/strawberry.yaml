# A medium strawberry lying on its side; red with yellow seeds (the texture dots).
name: strawberry
description: Medium strawberry; firm-elastic flesh that bruises under moderate force.
shape: ellipsoid
size_mm: [30, 34, 30]
mass_g: 17            # medium strawberries weigh 12-25 g
appearance:
  colors_bgr: [[45, 40, 200], [70, 190, 225]]   # red flesh, yellow achenes (seeds) as dots
  texture: {dots: 0.15, texels: 32, contrast: 0.4}
young_pa: 300000      # strawberry flesh E ~ 0.2-0.6 MPa (compression/puncture tests of fresh strawberries)
poisson: 0.35
damping: 0.002
yield_strain: 0.12    # bruising: permanent set beyond ~10 % compression (estimate)
friction: 0.6
damage: {max_pad_force_n: 8, max_strain: 0.15}
placement: {x_mm: [-3, 3], y_mm: [-4, 4], yaw_deg: [-15, 15]}
sources:
  - "Strawberry flesh modulus 0.2-0.6 MPa and bruising above ~5-10 N: postharvest firmness literature (order of magnitude)"
