# Harder: the platform drives at 0.3 m/s under a 16 ms exposure (about 5 mm of smear, more
# while the drone tilts), a noisy, defocused sensor, the light dimmed to 35 % for most of the
# descent, and a mocap system that drops out about once a second.
scenario:
  name: blur_dropouts
  description: moving platform at 0.3 m/s, 16 ms exposure, noise 8, defocus, dimming, mocap dropouts
  duration_s: 75
  moving_platform: true
  kf: kf_agile.yaml
  drone_start: [-0.45, -0.05, 0.15]  # on the floor beside the plate
vehicle:
  start: [-0.5, -0.5, 0.15]
  segment_duration_s: [55]
  segment_speed_mps: [0.3]
  segment_yaw_rate_rps: [0.0]
camera_sim:
  exposure_s: 0.016
  max_blur_subframes: 12
  noise_sigma: 8.0
  defocus_sigma_px: 1.0
  exposure_start_s: [7.0]
  exposure_duration_s: [6.0]
  exposure_gain: [0.35]
mocap_sim:
  dropout_probability: 0.008      # per sample at 120 Hz: about one dropout a second
  dropout_mean_s: 0.05
