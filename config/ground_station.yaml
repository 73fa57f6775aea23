# ground_station configuration. Every value can be overridden on the command line with
# --set section.key=value; `ground_station --help-params` lists them all with units and ranges.
link:
  bind_address: 0.0.0.0   # numeric address to listen on
  port: 6934              # not 5760, ArduPilot SITL's MAVLink port: see docs/design.md, The link
  heartbeat_period_s: 0.1
  peer_timeout_s: 0.5     # a drone silent this long is dropped
mocap:
  enabled: true
  server: 127.0.0.1:3883  # the VRPN server (OptiTrack Motive, Vicon Tracker, or the simulator)
  mode: udp               # udp: VRPN's default; tcp: one TCP connection for everything
  frame: y_up             # the mocap axes with x forward: ned, z_up (Vicon) or y_up (Motive)
  scale: 1.0              # mocap units to metres
  drone_body: drone       # rigid-body (tracker) names, optionally NAME@SENSOR
  target_body: ugv
  stale_after_s: 0.2
camera:
  calibration: camera_ardrone2_bottom.yaml  # OpenCV calibration YAML, relative to config/
  layout: marker_earuco.yaml
  q_body_cam: [0.7071067811865476, 0.0, 0.0, 0.7071067811865476]  # looking down, image top to the nose
  t_body_cam: [0.0, 0.0, 0.02]                                     # m, forward right down
mavlink:
  output: ""              # udp://HOST:PORT or serial:///dev/DEVICE:BAUD: each answer as a LANDING_TARGET to an autopilot
  flavour: px4            # px4 or ardupilot: see docs/px4-ardupilot.md
  target: predicted       # predicted (N steps ahead), filtered or measured
  lead_s: 0               # predicted: this much further ahead; about 1 / MPC_XY_P for a moving platform
  system_id: 1            # the drone's autopilot's MAVLink system id
