# The default simulated cell at 848x480: the same MuJoCo hand, arm and object, a finer camera so
# that estimate_stiffness (deformation: image) resolves the pads' gap to ~0.3 mm per pixel, and a finer
# collision mesh on the soft items and mass-independent contacts for light items (the measurement
# cell of `vfgrasp bench stiffness`). Everything else is sim.yaml's.
extends: sim.yaml
description: Simulated cell at 848x480 (stiffness from the pads' gap in the image), otherwise the default sim cell.
resolution: 848x480   # the pads' gap in the image resolves ~0.3 mm per px here (estimate_stiffness deformation: image)
flex_min_vertices: 6  # soft items' collision vertices per axis: the small ones then touch a pad alike whatever
                      # their yaw, so their probed stiffness repeats
contact_floor_mass_g: 10  # items lighter than 10 g get a 10 g item's contact stiffness (MuJoCo's scales with the
                      # mass: a 2 g chip sinks ~0.7 mm into a pad at 1.5 N and reads as a soft item); the
                      # default cell keeps MuJoCo's contact, on which the product recipes' values hold
