# The paper's static experiment with the marker hidden for 3 s in the middle of the descent
# (something dark covers the whole view): the drone must hold, climb to search, find the
# marker again and land.
scenario:
  name: occluded_descent
  description: static platform, the whole view occluded for 3 s during the descent
  duration_s: 60
  moving_platform: false
  kf: kf_paper_static.yaml
  drone_start: [0.5, -0.05, 0.0]
vehicle:
  start: [0.5, -0.5, 0.0]
camera_sim:
  occlusion_start_s: [8.0]
  occlusion_duration_s: [3.0]
  occlusion_rect: [0.0, 0.0, 1.0, 1.0]
