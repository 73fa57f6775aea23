# Harder: the platform drives a curve, then speeds up. The filter's constant-velocity model is
# wrong in the turn and while the speed changes; the measurements keep pulling it back.
scenario:
  name: turning_platform
  description: platform turning at 0.12 rad/s, then speeding up to 0.25 m/s
  duration_s: 75
  moving_platform: true
  kf: kf_agile.yaml
  drone_start: [-0.45, -0.05, 0.0]
vehicle:
  start: [-0.5, -0.5, 0.0]
  segment_duration_s: [8, 14, 40]
  segment_speed_mps: [0.15, 0.15, 0.25]
  segment_yaw_rate_rps: [0.0, 0.12, -0.05]
