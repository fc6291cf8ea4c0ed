# A frankfurter-style sausage lying across the fingers (its length along y).
name: sausage
description: Firm skin, slightly elastic; a sausage lying across the fingers.
shape: cylinder
axis: y
size_mm: [24, 100, 24]
mass_g: 47            # cylinder volume 45 cm^3 x ~1.05 g/cm^3 (meat emulsion density)
appearance:
  colors_bgr: [[60, 95, 175]]
  texture: {dots: 0.12, texels: 40, contrast: 0.4}
young_pa: 200000      # frankfurters in compression: apparent moduli of 0.1-0.3 MPa (texture-analysis studies of emulsion sausages)
poisson: 0.4          # water-rich meat gels are nearly incompressible
damping: 0.002
yield_strain: 0.25    # skin splits / permanent dent beyond ~25 % (estimate)
friction: 0.5         # moist casing on rubber pads (estimate)
damage: {max_pad_force_n: 25, max_strain: 0.3}
placement: {x_mm: [-4, 4], y_mm: [-8, 8], yaw_deg: [-8, 8]}
sources:
  - "Emulsion sausage compression moduli 0.1-0.3 MPa: texture-profile-analysis literature on frankfurters (order of magnitude)"
  - "The visual-feedback paper (docs/method.md §8): sausage grasped 5/5, no damage"
