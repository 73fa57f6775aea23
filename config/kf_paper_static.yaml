# The paper's Kalman filter for the static platform, state order
# [x y z psi vx vy vz omega]: world position (m) and heading (rad) of the target, then rates.
kf:
  x0: [0.5, -0.5, -0.2, 0.0, 0.0, 0.0, 0.0, 0.0]
  P0: [2.25, 2.25, 1e-27, 2.25, 1e-27, 1e-27, 1e-27, 1e-27]
  Q: [1e-14, 1e-14, 1e-14, 1e-14, 1e-14, 1e-14, 1e-14, 1e-14]
  R: [0.49, 0.49, 0.49, 0.0002099601]   # 0.7^2 three times, 0.01449^2
  N: 5
  nominal_dt_s: 0.016666666666666666
  missed_detection: hold_last
