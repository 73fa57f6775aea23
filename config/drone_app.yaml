# drone_app configuration. Every value can be overridden on the command line with
# --set section.key=value; `drone_app --help-params` lists them all with units and ranges.
drone:
  id: ardrone2-01
  camera_model: ardrone2_bottom
link:
  host: 127.0.0.1         # the ground station's numeric address
  port: 5760
  heartbeat_period_s: 0.1
  peer_timeout_s: 0.5     # the ground station silent this long: reconnect
  reconnect_min_s: 0.1
  reconnect_max_s: 2.0
mission:
  hover_altitude_m: 1.5     # the paper's hover before the descent
  align_error_m: 0.10       # aligned when this close to the predicted target, horizontally
  descent_rate_mps: 0.2     # slow, to keep the images sharp
  touchdown_height_m: 0.15  # over the plate, where the motors stop
  link_lost_land_after_s: 5.0
mocap:
  enabled: true
  server: 127.0.0.1:3883  # the VRPN server; with --platform sim, where the simulator serves it
  mode: udp
  frame: y_up
  drone_body: drone
  target_body: ugv
