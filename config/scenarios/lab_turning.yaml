# turning_platform's route (a curve at 0.12 rad/s, then faster) with the errors of
# lab_static.yaml: a lab's camera, stamp, mocap and link errors at a typical size, each
# commented with why. The figures these give are what the simulator makes of those errors, with
# the image and force sources of a lab beside them (a rolling shutter, vibration, uneven light,
# wind, ground effect, a sagging battery, a plate that rocks).
# `drone_app --help-params` lists every key of these sections.
scenario:
  name: lab_turning
  description: platform turning at 0.12 rad/s, then at 0.25 m/s, with a lab's errors (camera, stamps, mocap, link, image, air)
  duration_s: 75
  seed: 1
  moving_platform: true
  # The filter with a motion model that turns (ours): turning_platform keeps kf_agile.yaml's
  # constant velocity, to show what that model does on a curve.
  kf: kf_turning.yaml
  drone_start: [-0.45, -0.05, 0.0]
  # Answers over the lab's Wi-Fi: most near the median, a long tail, a few lost.
  link_latency_s: 0.025
  link_latency_p99_s: 0.08
  answer_loss: 0.01
vehicle:
  # Parked by hand, 10 cm from turning_platform's start (kf_turning.yaml starts from the first
  # measurement, not from its x0).
  start: [-0.43, -0.57, 0.0]
  plate_height_m: 0.2
  # A UGV's plate rocks on its suspension and its wheels' bumps.
  bob_amplitude_deg: 1.0
  bob_frequency_hz: 2.0
  segment_duration_s: [8, 14, 40]
  segment_speed_mps: [0.15, 0.15, 0.25]
  segment_yaw_rate_rps: [0.0, 0.12, -0.05]
# The camera is not quite its files. The station measures through camera_ardrone2_bottom.yaml
# and the mount of its camera section (the defaults, as here); the simulator draws through
# these errors on top of them.
camera_errors:
  # A calibration from a few dozen views of a board in a lab is good to a few per cent in
  # focal length and a few pixels in principal point, and a wide bottom camera keeps some
  # barrel distortion that a nominal file leaves out.
  focal_scale: 0.03
  principal_point_px: [4, -3]
  distortion: [-0.08, 0.02, 0, 0, 0]
  # A camera screwed to the hull by hand and never measured: a degree or two of tilt and a
  # centimetre of offset are what a ruler and a spirit level leave.
  mount_rotation_deg: [0, 1.5, 0]
  mount_offset_m: [0.01, 0, 0]
camera_sim:
  # An indoor arena under fluorescent light: a longer shutter and more sensor noise than the
  # paper scenarios.
  exposure_s: 0.012
  noise_sigma: 5.0
  # A V4L2 buffer is stamped when its readout ends, not at mid-exposure: tens of
  # milliseconds late on such cameras, scattered by the driver's scheduling.
  stamp_offset_s: 0.025
  stamp_jitter_s: 0.003
  # A CMOS sensor's rows are read one after another: about 10 ms top to bottom at this size.
  readout_s: 0.012
  # Photon noise on top of the read noise, a cheap wide lens that darkens the corners, and
  # ceiling lights to one side.
  shot_noise: 0.05
  vignetting: 0.3
  light_gradient: 0.2
  light_angle_deg: 30
  # Streamed over the lab's Wi-Fi at a quality that keeps a frame near 10 kB.
  jpeg_quality: 75
  # The airframe's motors shake the camera's board a little; the hull damps it.
  vibration_px: 0.4
  vibration_hz: 40
mocap_sim:
  rate_hz: 120
  position_noise_m: 0.0005
  angle_noise_rad: 0.002
  # Motive to the drone over the lab's network and Wi-Fi: a few milliseconds, scattered.
  latency_s: 0.008
  latency_jitter_s: 0.002
  # Rigid bodies defined by hand in Motive: the origin where the markers' centroid fell and
  # the axes as the body was placed, not the airframe's or the marker's.
  drone_body_rotation_deg: [0.5, -0.8, 0.3]
  drone_body_offset_m: [0.01, 0, 0]
  platform_body_rotation_deg: [0, 0, 1.0]
  platform_body_offset_m: [0.03, 0, 0]
airframe:
  # The plate is within a rotor's diameter of the rotors for the last few centimetres.
  ground_effect: true
  rotor_radius_m: 0.1
  # A 3-cell pack sagging under load: a tenth of the thrust gone by the time it is empty.
  thrust_loss_empty: 0.1
wind:
  # No wind indoors, but the air conditioning's draught and the drone's own recirculation off
  # the walls: a few tenths of a metre per second, gusting over a second or two.
  mean_mps: [0.24, 0.18, 0]
  gust_sigma_mps: 0.3
  gust_tau_s: 1.5
