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
