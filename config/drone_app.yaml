# drone_app configuration. Every value can be overridden on the command line with
# --set section.key=value; `drone_app --help-params` lists them all with units and ranges.
drone:
  id: ardrone2-01
  camera_model: ardrone2_bottom
link:
  host: 127.0.0.1         # the ground station's numeric address
  port: 6934              # the ground station's (not 5760, ArduPilot SITL's MAVLink port)
  heartbeat_period_s: 0.1
  peer_timeout_s: 0.5     # the ground station silent this long: reconnect
  reconnect_min_s: 0.1
  reconnect_max_s: 2.0
mission:
  hover_altitude_m: 1.5     # ours: the paper hovers "at a fixed altitude" and gives none (section V)
  align_error_m: 0.10       # aligned when this close to the predicted target, horizontally
  descent_rate_mps: 0.2     # ours: slow, to keep the images sharp (the paper gives no rate)
  touchdown_height_m: 0.15  # ours: the paper stops at "a constant height small enough" (section V)
  # true: from the touchdown height, descend onto the plate and stop the motors on contact
  # rather than dropping from that height (docs/design.md has what it changes).
  land_on_contact: false
  link_lost_land_after_s: 5.0
  # true: before landing, fly the calibration pattern over the static marker and record it for
  # ground_station calibrate-rig (the mission.calibration_* keys shape the pattern).
  calibration_flight: false
mocap:
  enabled: true
  server: 127.0.0.1:3883  # the VRPN server; with --platform sim, where the simulator serves it
  mode: udp
  frame: y_up
  drone_body: drone
  target_body: ugv
runner:                   # how the flight loop drives real hardware (--platform ardrone2)
  realtime_priority: 50   # SCHED_FIFO for the control thread; 0 for normal scheduling
  lock_memory: true
  jpeg: true
  jpeg_quality: 85
  battery_low_v: 10.2     # 3 cells
  moving_platform: false  # true when the platform drives: track it on mocap first
  telemetry_period_s: 1.0
  # The pose each image is sent with: the newest (false), or the one of the instant the image
  # shows, stamp_offset_s before its stamp, and the image stamped so. Set both from what
  # `ground_station calibrate-rig` prints; the simulator honours them too.
  pose_at_stamp: false
  stamp_offset_s: 0.0
ardrone2:                 # the AR.Drone 2's devices (--platform ardrone2); see docs/lab-guide.md
  gpio_device: /dev/gpio
  navboard_device: /dev/ttyO1
  motor_device: /dev/ttyO0
  camera_device: /dev/video2
  i2c_device: /dev/i2c-1
  motor_select_active_high: false  # public sources disagree: flip it if no motor answers
  command_timeout_s: 0.05          # the watchdog stops the motors after this silence
  calibration_samples: 400         # 2 s still and level at start-up
