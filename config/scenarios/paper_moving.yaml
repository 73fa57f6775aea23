# The paper's second experiment: the platform drives slowly in a straight line. The drone
# hovers near it, tracks it on mocap while the filter converges, then aligns on the filter's
# N-step prediction and lands on the moving plate. The paper does not give the speed; 0.15 m/s
# is a slow JetRacer.
scenario:
  name: paper_moving
  description: platform driving straight at 0.15 m/s, the paper's second experiment
  duration_s: 60
  seed: 1
  moving_platform: true
  kf: kf_paper_moving.yaml
  drone_start: [-0.45, -0.05, 0.15]  # on the floor beside the plate
vehicle:
  start: [-0.5, -0.5, 0.15]       # the paper's x0: x, y, heading 0.15 rad
  plate_height_m: 0.2
  segment_duration_s: [45]
  segment_speed_mps: [0.15]
  segment_yaw_rate_rps: [0.0]
camera_sim:
  exposure_s: 0.008
  noise_sigma: 2.0
mocap_sim:
  rate_hz: 120
