# Harder: a long exposure (heavy motion blur), a noisy dim sensor with a light dimming for a
# while, and a mocap system that drops out now and then.
scenario:
  name: blur_dropouts
  description: moving platform, 14 ms exposure, noise 6, dimming, mocap dropouts
  duration_s: 75
  moving_platform: true
  kf: kf_paper_moving.yaml
  drone_start: [-0.45, -0.05, 0.15]  # on the floor beside the plate
vehicle:
  start: [-0.5, -0.5, 0.15]
  segment_duration_s: [55]
  segment_speed_mps: [0.15]
  segment_yaw_rate_rps: [0.0]
camera_sim:
  exposure_s: 0.014
  max_blur_subframes: 12
  noise_sigma: 6.0
  defocus_sigma_px: 0.6
  exposure_start_s: [12.0]
  exposure_duration_s: [4.0]
  exposure_gain: [0.45]
mocap_sim:
  dropout_probability: 0.002      # per sample at 120 Hz: about one dropout every 4 s
  dropout_mean_s: 0.05
