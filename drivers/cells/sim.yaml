# The default cell: MuJoCo T-42-like hand on a four-axis arm stand-in, eye-in-hand D405-like
# camera, one catalogue object (drivers/sim/objects/). Time moves one frame period per camera
# read, so a run is deterministic and independent of CPU speed.
kind: sim
description: Simulated T-42 hand, MG400-like arm, D405-like RGB-D camera (MuJoCo).
resolution: 424x240   # 424x240 | 640x480 | 848x480
fps: 30               # D405 profiles: 6, 15, 30, 60, 90
object: sausage       # a name from `vfgrasp sim objects`, or a path to an object YAML file
seed: 0               # placement offsets and depth noise
placement_offset_mm: [0, 0]  # fixed [dx, dy] (mm, each within +-50) added to every drawn placement,
                      # in the hand's frame: x along the closing axis, y across the fingers
flex_min_vertices: 4  # soft items' collision vertices per axis, 4..8 (sim_848 uses 6: finer contact,
                      # repeatable stiffness probes; the product recipes' values hold on 4)
contact_floor_mass_g: 0  # 0: MuJoCo's contact, whose stiffness scales with the item's mass; > 0: items
                      # lighter than this many g get that mass's contact stiffness (sim_848: 10)
camera_in_hand:       # the eye-in-hand camera in the hand frame (mm; origin at the TCP, x along the
  position_mm: [0, -95, 75]   # closing axis, y across the fingers, z up): its optical centre and
  look_at_mm: [0, 0, 0]       # the point it aims at (image x along hand x); the sim builds its camera here
depth_noise:          # stereo-like depth error and holes (all off by default)
  sigma_mm_at_1m: 0.0 # depth error sigma at 1 m, grows with z^2
  hole_fraction: 0.0  # random dropouts
  edge_holes: false   # holes at depth discontinuities
randomise:            # domain randomisation per seed, in random streams of its own (placements stay as they are)
  enabled: false      # off here: `vfgrasp run` and the tests see the object file's values; the benches turn it on
  mass: 0.15          # relative half-widths of uniform draws around the file's values: mass x [0.85, 1.15]
  friction: 0.20
  size: 0.08          # per axis (equal sizes keep equal: round items stay round)
  young: 0.25         # Young's modulus of soft items
  damage: 0.25        # max pad force and max strain: ground truth judges with the drawn limits
  colour: 0.06        # the item's colours, per channel (never into the hand's colour range)
  lighting: 0.20      # light intensity
  light_tilt_deg: 10  # the top light's direction, tilted up to this angle
  rgb_noise_sigma: 2.0  # Gaussian colour noise on every camera frame (grey levels)
safe_state:
  hand: hold          # hold | open | relax
  current_ma: 150     # current limit while holding (mA)
