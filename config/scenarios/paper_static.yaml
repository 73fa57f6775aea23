# The paper's first experiment: a static platform. The drone takes off near it, hovers with
# the marker in view (at 1.5 m, ours: the paper gives no altitude), aligns over the prediction
# and descends slowly onto it.
# `drone_app --help-params` lists every key of these sections.
scenario:
  name: paper_static
  description: static platform, the paper's first experiment
  duration_s: 60
  seed: 1
  moving_platform: false
  kf: kf_paper_static.yaml
  drone_start: [0.5, -0.05, 0.0]  # x, y (m), yaw (rad), on the floor beside the plate
vehicle:
  start: [0.5, -0.5, 0.0]         # the paper's x0: x, y, heading
  plate_height_m: 0.2
  segment_duration_s: []
  segment_speed_mps: []
  segment_yaw_rate_rps: []
camera_sim:
  exposure_s: 0.008
  noise_sigma: 2.0
mocap_sim:
  rate_hz: 120
  position_noise_m: 0.0005
  angle_noise_rad: 0.002
