# Transport: lift and carry along a path with disturbances (fast accelerations and a lateral
# shake, like the paper's predefined path) while the drop and rotation guards watch, then set
# the object down at the place pose.
subtree: transport
version: 1
description: Guarded lift along a disturbing path, then place.
params:
  lift_mm: 60
  path: []                    # waypoints after the straight lift
  speed_mm_s: 150
  accel_mm_s2: 3000
  drop_px: 5.0
  rotation_deg: 8.0
  on_detection: tighten
  tighten_step: 0.03
  max_tightens: 3
  place_pose: null            # required
tree:
  sequence:
    memory: true
    children:
      - lift: {lift_mm: $lift_mm, to: $path, speed_mm_s: $speed_mm_s, accel_mm_s2: $accel_mm_s2,
               drop_px: $drop_px, rotation_deg: $rotation_deg, on_detection: $on_detection,
               tighten_step: $tighten_step, max_tightens: $max_tightens}
      - place: {to: $place_pose}
