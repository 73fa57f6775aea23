# drone_app --platform companion: a PX4 or ArduPilot vehicle's companion computer (a Raspberry
# Pi class board) with a downward camera. It streams the camera to the ground station and hands
# each answer to the autopilot as a LANDING_TARGET; the autopilot flies and lands.
# docs/px4-ardupilot.md walks through it. Every value can be overridden with --set section.key=value.
drone:
  id: companion-01
  camera_model: companion_bottom  # the ground station's camera.calibration must be this camera's
link:
  host: 127.0.0.1         # the ground station's numeric address
  port: 6934
mocap:
  # The drone's pose comes from the autopilot (companion.pose); the mocap, where enabled, adds
  # the platform's pose to each image (the check that the filter has converged to the truth).
  enabled: false
  server: 127.0.0.1:3883
  frame: y_up
  drone_body: drone
  target_body: ugv
runner:
  jpeg: true
  jpeg_quality: 85
  # Each image with the pose of the instant it shows, stamp_offset_s before its stamp
  # (`ground_station calibrate-rig` measures it).
  pose_at_stamp: true
  stamp_offset_s: 0.0
companion:
  camera_device: /dev/video0
  camera_width: 640
  camera_height: 480
  camera_format: yuyv     # v4l2-ctl -d /dev/video0 --list-formats-ext lists the camera's
  camera_fps: 30
  pose: autopilot
  camera_position_m: [0.0, 0.0, 0.0]  # in the body frame, FRD; ArduPilot's PLND_CAM_POS
mavlink:
  # The autopilot's link: a TELEM port (serial:///dev/ttyAMA0:921600), or a MAVLink router's
  # UDP endpoint (udp://127.0.0.1:14540).
  output: serial:///dev/ttyAMA0:921600
  flavour: px4
  target: predicted
  system_id: 1
  component_id: 191
  autopilot_component_id: 1
  world_yaw_deg: 0.0
  lead_s: 0.0
