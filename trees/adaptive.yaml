# Adaptive: ONE recipe for any product (method B on the two-finger cell). After contact a short
# exploratory squeeze recognises the stiffness (Hooke's law, least squares); the hold then starts at
# the least force that carries the item through the lift acceleration (2 mu F against its weight and
# inertia, with a margin) and rises only when the item is seen to slip (the drop and rotation guards,
# a grip force lost), in steps, never past its ceiling: the force at which the predicted deformation
# F / k reaches the allowed strain, the servo's max_force_n, and below the tree the recipe's
# max_grip_force_n. No per-product numbers: mass is estimated from the item's measured volume at an
# assumed density (density_g_cm3), friction is a conservative food-on-rubber assumption.
# - Probe fit refused (poor R^2): the visual squeeze of method A establishes the grasp and the servo
#   holds whatever force it reached; but when the probe's secant stiffness (its force over its
#   deformation) says that the force carrying the item would compress it past the allowance (a very
#   soft gel or dough, pressed to the probe's strain limit with a fraction of that force), the
#   attempt ends unpicked instead (soft_limit): a squeeze would crush it. If that squeeze left no grip, the servo's carry-the-estimated-
#   mass fallback is capped at the refused probe's peak force: a size-based mass is far too high for
#   a light porous item, and the force that would carry it crushes it. The squeeze itself is not
#   capped at the probe force: a heavy wet item whose probe is refused needs the squeeze's grip.
# - Probe fitted, but no force both carries the size-estimated mass and keeps F / k under the allowed
#   strain (hold_feasible fails): the stiffness cannot choose, the visual squeeze decides and the
#   servo holds what it reached (infeasible: present). The F / k limit from the probe's k caps it
#   only when no squeeze ended on its grasp index: a probe can read k low, and holding at that limit
#   loosens a grip the squeeze made safely, while holding past the probe's force extrapolates its line.
# - The servo acts on the larger pad reading (grip_force: max): a finger touching a round or thin item
#   off its sensing pad reads ~0 N while the item, held between the two, presses both equally.
# - An item recognised as hard is servoed like any other: its k is only a lower bound, so its ceiling
#   is max_force_n. Every servo takes over from the hand's last command: a loaded finger lags it, so
#   restarting from the present closure would loosen the grip.
# - The lift's first mm go slowly (lift_off_mm): an item held too weakly slides while still on the
#   table, where the drop guard sees it and the hold rises before the item is carried; the lift then
#   lowers the item back onto the table and starts again with the tighter grip (re-seat). A slip there
#   with the hold at its ceiling asks for a regrasp: re-seating would only try the same grip again.
# - The place's descent ends where the table pushes the item up into the hand (an item that slid in
#   the grip meets the table early) and its last mm go slowly: a rigid item held firmly meets the
#   table with an impact that grows with the speed.
# - Where the pads meet the item: `approach` measures it in depth before the grasp; a low, flat one (a
#   curved chip: 22 mm high, 42 wide) is met under its equator with pre-shaped fingers 4 mm lower (met
#   above it, the converging pads wedge it out downward). Low there, a rigid chip rides up between the
#   pads as they close, so the finger travel reads like a soft item's; the probe's refused travel fit is
#   then checked in the image (the pads' gap at the contact did not close: hard), the hold stays below
#   the force at which the fingers began to travel past the contact (0.8 of it: pressing harder
#   squeezes it up and out), and an item seen moving up into the hand is not tightened on.
# - After the release the hand rises a little and looks: the item must stand where it was set down.
# Per-product recipes may `extends: adaptive.yaml` and override a parameter.
recipe: adaptive
version: 1
description: Stiffness recognition, then a force-servoed pick and place for any product.
extends: base/food.yaml
object: {sim: sausage}
limits:
  max_current_ma: 1000         # the servo needs ~8 N per finger on heavy rigid items (pads get ~15 % of the tendon force)
  max_grip_force_n: 9          # per finger whatever a stage asks: the servo's ceiling (max_force_n) and its transients
params:
  low_item_mm: 26             # items lower than this, flatter than 0.6 (height / width) and fitting the pre-shaped
                              # fingers are approached low (approach); the sausage (25 high, 30 wide) is not flat
  probe_force_n: 1.0          # the exploratory squeeze stops at this force per finger...
  probe_strain: 0.06          # ...or at this compression / width, whichever comes first
  allowed_strain: 0.15        # compression allowed while holding
  friction: 0.3               # assumed pad / product friction (wet or fatty foods are lower)
  density_g_cm3: 0.5          # turns the measured volume into the mass to carry: half water's, between porous
                              # baked goods (0.2-0.5) and meat or fruit (~1); a heavier item slips at the slow
                              # start and the hold rises there
  lift_accel_m_s2: 5.0        # the path's largest acceleration the grip must carry through
  max_force_n: 8.0            # most force per finger the servo may ask for
  slip_boost: 0.5             # each slip seen (a guard detection, the grip force lost) raises the hold by half...
  slip_step_n: 0.5            # ...and at least 0.5 N, up to the ceiling (the deformation limit, max_force_n)
  lift_off_mm: 10             # the lift's first mm go slowly: an item held too weakly slides while still on
  lift_off_speed_mm_s: 10     # the table, where the drop guard sees it (~1 px per mm of slip), the hold rises
                              # and the lift re-seats it (back down, then the slow start again)
  touchdown_mm: 3             # the place's descent stops where the item stays on the table while the hand
                              # goes down (seen in depth): an item that slid down in the grip meets it early
  touchdown_force_n: 2        # ...or where a finger's force reading rose 2 N: a flat item that met the table
                              # tilted wedges into one pad, and driving on presses it past its damage force
  place_slow_last_mm: 8       # ...and its last 8 mm go at 10 mm/s: a firmly held rigid item meets the table
                              # with an impact that grows with the speed (a 0.7 N hold spiked to 3.5 N at 40 mm/s)
  max_tightens: 8             # slips the lift and the place take (each raises the hold) before asking for a regrasp
  on_detection: tighten       # a guard detection tightens the grip: for a hard item (held by its closure, below)
                              # that stands; for the others the servo's command wins and it raises its target
  inward: note                # an item pushed up into the hand (squeezed out of the converging pads) is not
                              # tightened: that squeezes it out faster (a flat chip held low)
  deformation: travel         # travel | width | image (the pads' gap in the image; use a fine camera, e.g. the sim_848 cell)
  deformation_resolution_mm: 0.05   # squeezes below this are "hard" (a lower bound on k)
  image_check_px: 1.0         # a refused travel fit whose pads' gap at the contact closed by less than a pixel
                              # in the image (0.54 mm at the pads on the 424x240 camera) is a hard item that moved
                              # (the chip: 0.3 mm; the tofu, whose fit a chip's resembles, 1 mm and more)
  contact_stall_frames: 2     # a finger counts as stopped when it closes under 30 % of its free speed over
  contact_stall_closure: 0.006  # 2 frames (free: 0.3 closure/s = 0.01 per frame at 30 fps); a finger that
                              # meets a round item above its equator slows like this and then rides over it
  contact_force_n: 0.2        # a finger overlapping the item in the image touches it once it feels this much
                              # (soft, light and round items give way or roll, so the finger never stalls):
                              # 4 sigma of the current-force calibration (sigma < 0.05 N), far under any
                              # item's damage force (the chip breaks at ~3 N)
tree:
  sequence:
    memory: true
    children:
      - include: subtrees/prepare.yaml
        with: {grasp_pose: $grasp_pose}
      - approach: {low_below_mm: $low_item_mm}
      - retry:
          attempts: 3
          child:
            sequence:
              memory: true
              children:
                - regrasp: {max_regrasps: $max_regrasps}
                - close_until_contact: {speed: $contact_speed, stall_frames: $contact_stall_frames,
                                        stall_closure: $contact_stall_closure,
                                        contact_force_n: $contact_force_n}
                - selector:
                    memory: true
                    children:
                      - sequence:
                          memory: true
                          children:
                            - estimate_stiffness: {probe_force_n: $probe_force_n, max_strain: $probe_strain,
                                                   deformation: $deformation,
                                                   resolution_mm: $deformation_resolution_mm,
                                                   image_check_px: $image_check_px}
                            # no force both carries the size-estimated mass and keeps F / k under the
                            # allowed strain: the stiffness cannot choose, the visual squeeze decides
                            - hold_feasible: {allowed_strain: $allowed_strain, friction: $friction,
                                              accel_m_s2: $lift_accel_m_s2, density_g_cm3: $density_g_cm3}
                      # ...unless a refused probe says the item is too soft to carry at all (a gel): then
                      # the attempt ends, and no regrasp presses it again
                      - sequence:
                          memory: true
                          children:
                            - soft_limit: {allowed_strain: $allowed_strain, friction: $friction,
                                           accel_m_s2: $lift_accel_m_s2, density_g_cm3: $density_g_cm3}
                            - squeeze: {thresholds: $squeeze_thresholds, speed: $squeeze_speed,
                                        max_travel: $max_travel}
                - timeout:                # reach the grip force before the arm moves
                    duration_s: 1.5
                    child:
                      force_hold: {allowed_strain: $allowed_strain, friction: $friction,
                                   accel_m_s2: $lift_accel_m_s2, max_force_n: $max_force_n,
                                   density_g_cm3: $density_g_cm3,
                                   fallback: present, infeasible: present, grip_force: max, current_ma: 1000,
                                   duration_s: 0.2}
                - parallel:
                    policy: success_on_one
                    children:
                      - include: subtrees/transport.yaml
                        with: {place_pose: $place_pose, lift_mm: $lift_mm, disturbance: $disturbance,
                               max_accel_mm_s2: $shake_accel_mm_s2, drop_px: $drop_px,
                               rotation_deg: $rotation_deg, on_detection: $on_detection, inward: $inward,
                               lift_off_mm: $lift_off_mm, lift_off_speed_mm_s: $lift_off_speed_mm_s,
                               max_tightens: $max_tightens, place_max_tightens: $max_tightens,
                               touchdown_mm: $touchdown_mm, touchdown_force_n: $touchdown_force_n,
                               place_slow_last_mm: $place_slow_last_mm}
                      # ticked after the transport: lift and place command the grasp's closure each
                      # tick, and the hand sends the last command, so the servo's closure wins
                      - force_hold: {allowed_strain: $allowed_strain, friction: $friction,
                                     accel_m_s2: $lift_accel_m_s2, max_force_n: $max_force_n,
                                     slip_boost: $slip_boost, slip_step_n: $slip_step_n,
                                     density_g_cm3: $density_g_cm3, fallback: present, infeasible: present, grip_force: max, current_ma: 1000}
      - release: {}
      - verify_place: {}
