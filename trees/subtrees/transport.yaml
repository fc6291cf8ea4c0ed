# Transport: lift and carry along a path with the paper's kind of disturbances (a fast lift and
# quick strokes) while the drop and rotation guards watch, then set the object down.
# The recipe gives the parameters (`with:`); one left unset, or given null, keeps the stage's
# declared default (the carry height: the value below).
subtree: transport
version: 1
description: Guarded lift along a disturbing path, then place.
params:
  place_pose: null            # where the object is set down (z: the grasp height)
  carry_height_mm: 60         # the path ends this far above the place pose
  lift_mm: null
  lift_off_mm: null           # the lift's first mm at lift_off_speed_mm_s (0: no slow start)
  lift_off_speed_mm_s: null
  disturbance: null           # none | fast | shake | paper
  amplitude_mm: null
  cycles: null
  axis: null                  # the shake's direction: x | y | z (z: up and down, with gravity)
  max_speed_mm_s: null
  max_accel_mm_s2: null
  drop_px: null
  rotation_deg: null
  on_detection: null          # tighten | fail | ignore
  inward: null                # react | note: a drop reading towards the palm (the item pushed up into the hand)
  tighten_step: null
  max_tightens: null
  settle_frames: null         # after a tightening the lift's guards pause this many frames
  place_drop_px: null         # the drop guard while placing (0: off), before the final descent
  place_on_detection: null    # tighten | fail | ignore
  place_tighten_step: null
  place_max_tightens: null
  set_down_speed_per_s: null  # open slowly at the place pose to set the item down (0: keep the grip)
  set_down_closure: null
  touchdown_mm: null          # the final descent ends where the item stays on the table while the hand goes down
  touchdown_force_n: null     # ...or where a finger's force reading rose this much (the item pressed on the table)
  place_slow_last_mm: null    # the final descent's last mm go slowly (place's slow_speed_mm_s)
tree:
  sequence:
    memory: true
    children:
      - lift: {lift_mm: $lift_mm, lift_off_mm: $lift_off_mm, lift_off_speed_mm_s: $lift_off_speed_mm_s,
               disturbance: $disturbance, amplitude_mm: $amplitude_mm, cycles: $cycles,
               axis: $axis, max_speed_mm_s: $max_speed_mm_s, max_accel_mm_s2: $max_accel_mm_s2,
               drop_px: $drop_px, rotation_deg: $rotation_deg, on_detection: $on_detection, inward: $inward,
               tighten_step: $tighten_step, max_tightens: $max_tightens, settle_frames: $settle_frames}
      - place: {to: $place_pose, above_mm: $carry_height_mm, drop_px: $place_drop_px,
                on_detection: $place_on_detection, inward: $inward, tighten_step: $place_tighten_step,
                max_tightens: $place_max_tightens, set_down_speed_per_s: $set_down_speed_per_s,
                set_down_closure: $set_down_closure, touchdown_mm: $touchdown_mm,
                touchdown_force_n: $touchdown_force_n, slow_last_mm: $place_slow_last_mm}
