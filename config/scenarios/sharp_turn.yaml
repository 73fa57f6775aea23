# An ordinary route for a UGV in an arena: a circle of 1.5 m radius, 0.2 rad/s at 0.3 m/s, for
# the whole flight, under a 12 ms exposure. A constant-velocity filter trails the curve;
# kf_turning.yaml's coordinated turn follows it. The route and its figures are ours.
scenario:
  name: sharp_turn
  description: platform circling at 0.2 rad/s and 0.3 m/s (a 1.5 m radius), 12 ms exposure
  duration_s: 75
  moving_platform: true
  kf: kf_turning.yaml
  drone_start: [-0.45, -0.05, 0.0]
vehicle:
  start: [-0.5, -0.5, 0.0]
  segment_duration_s: [70]
  segment_speed_mps: [0.3]
  segment_yaw_rate_rps: [0.2]
camera_sim:
  exposure_s: 0.012
