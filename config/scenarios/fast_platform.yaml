# Harder: the platform drives at 0.4 m/s, more than twice the paper's speed; the prediction
# and the velocity setpoint have to carry the landing.
scenario:
  name: fast_platform
  description: platform driving straight at 0.4 m/s
  duration_s: 60
  moving_platform: true
  kf: kf_agile.yaml
  drone_start: [-1.45, -0.05, 0.0]
vehicle:
  start: [-1.5, -0.5, 0.0]
  segment_duration_s: [50]
  segment_speed_mps: [0.4]
  segment_yaw_rate_rps: [0.0]
camera_sim:
  exposure_s: 0.010
