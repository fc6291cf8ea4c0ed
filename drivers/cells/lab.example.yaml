# The lab's real cell: copy to lab.yaml, set serial, port and host, then check it with
#   vfgrasp doctor --cell lab.yaml
# before the first run (vfgrasp run RECIPE --cell lab.yaml). Facts: docs/hardware.md.
kind: hardware                 # real devices; each section below names its driver
cell: lab                      # the name used in run records
description: D405 over a T-42 hand (two XM430-W350) on a DOBOT MG400.
clock: monotonic               # the only clock for real devices (time.monotonic, never jumps)

camera_in_hand:                 # where the D405 sits on the hand (mm, hand frame: origin at the TCP midway
  position_mm: [0, -95, 75]     #   between the fingertip pads, x along the closing axis, y across the
  look_at_mm: [0, 0, 0]         #   fingers, z up): its optical centre and the point it aims at. Measure
                                #   it on your mount; regrasp (across), the tracked turn watch, the item's
                                #   size and the lift's rise use it. Omit it and they say so.
camera:
  driver: realsense            # realsense (live) | playback (a recording, see the end of this file)
  serial: "123456789012"       # the camera's serial number (quoted: it is text); omit for the only one
  width: 848                   # stream size in pixels; D405 profiles: 1280x720, 848x480, 640x480,
  height: 480                  #   640x360, 480x270, 424x240 (min-Z grows with resolution)
  fps: 30                      # 30, 15, 6 at 1280x720; up to 90 at the smaller sizes
  # exposure_us: 8000          # manual exposure in microseconds; omit for auto exposure
  # gain: 16                   # manual gain; omit to leave the camera's setting
  align: auto                  # auto (align depth to colour when the streams differ) | always | never
  filters: []                  # librealsense depth filters, in order: spatial, temporal, hole_filling
  # record_to: runs/lab.db3    # also record the live session (.db3 only); relative to this file

hand:
  driver: dynamixel            # Dynamixel Protocol 2.0 through dynamixel-sdk
  port: /dev/ttyUSB0           # the U2D2 adapter (set its FTDI latency_timer to 1 ms)
  baud: 1000000                # must match the servos (factory default 57600): 57600, 115200,
                               #   1000000, 2000000, 3000000, 4000000
  model: XM430-W350            # expected model, checked by ping: XM430-W350, XM430-W210,
                               #   XM540-W270, MX-64, MX-106 (Protocol 2.0 firmware)
  operating_mode: current_based_position  # or position (Goal Current then does not cap force)
  current_limit_ma: 1000       # hard cap written to Current Limit (EEPROM) at connect, mA
  default_current_ma: 300      # Goal Current after connect, mA (recipes lower or raise it)
  profile_velocity: 0          # Profile Velocity in 0.229 rpm units; 0 = as fast as possible
  return_delay_us: 0           # Return Delay Time; 0 makes a cycle ~3x cheaper than the 500 us default
  retries: 2                   # extra tries after a timeout or corrupt status packet (all counted)
  temperature_guard_c: 52      # above this a finger is not closed further (reported in its state)
  fingers:                     # closure 0 (open) and 1 (closed) in encoder counts, per finger
    left: {id: 1, open_counts: 205, closed_counts: 3071}    # Yale's 0.05 and 0.75 of a turn
    right: {id: 2, open_counts: 205, closed_counts: 3071}   # mirrored finger: swap the two values

arm:
  driver: mg400                # DOBOT MG400 TCP/IP protocol, controller V1.5 / V1.6
  host: 192.168.1.6            # the controller's LAN address (factory default)
  dashboard_port: 29999        # settings, queries, enable, errors
  motion_port: 30003           # queued MovL / MovJ
  feedback_port: 30004         # 1440-byte real-time feedback every 8 ms
  speed_factor: 50             # global SpeedFactor, 1-100 %
  max_linear_speed_mm_s: 500   # the arm's linear speed at 100 % (converts mm/s to SpeedL %)
  max_linear_accel_mm_s2: 2000 # the arm's linear acceleration at 100 % (converts to AccL %)
  arrival_tolerance_mm: 0.5    # a move is done within this distance of its target ...
  arrival_tolerance_deg: 0.5   #   ... and this rotation, with the robot no longer running
  enable_on_connect: true      # send EnableRobot when the arm is disabled at connect
  payload_kg: 0.0              # load passed to EnableRobot (0-0.5 kg); 0 = none given
  connect_timeout_s: 2.0       # TCP connect and first feedback
  reply_timeout_s: 2.0         # a dashboard or motion reply
  feedback_timeout_s: 0.5      # no feedback packet for this long is a device timeout
  reconnect_attempts: 3        # after a dropped connection (always reported once, then retried)
  reconnect_delay_s: 0.2       # pause between reconnect attempts after the first

feeder:
  driver: operator             # operator (asks a person at the terminal) | none (a conveyor, say)
  prompt: Place the item under the hand, then press Enter

safe_state:                    # what the hand does when a run stops abnormally
  hand: hold                   # hold | open | relax
  current_ma: 150              # current limit while holding, mA

# Playing back a recording instead of the live camera (e.g. one made from the simulated cell):
# camera:
#   driver: playback
#   path: recordings/sim_sausage.db3   # .db3 (or .bag where librealsense reads it); relative to this file
#   real_time: false                   # false = as fast as read; true = at the recorded rate
#   align: auto
#   filters: []

# Force source for stiffness recognition and the force servo (optional; none by default):
#   current: the Dynamixel present current through a calibrated tendon model; make the
#            calibration with `vfgrasp calibrate force --cell lab.yaml`
#   tactile: a grip sensor (Tekscan-like) through its link
# force:
#   source: current
#   calibration: force_calibration.yaml   # relative to this file
