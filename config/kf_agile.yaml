# Not the paper's: the moving-platform filter retuned for faster and turning vehicles. The
# velocity is less certain at the start and may wander more (P0 and Q of vx, vy, omega), a
# missed detection does not reuse the last measurement (that would tell the filter the
# platform stopped) but lets the prediction run on.
kf:
  x0: [-0.5, -0.5, -0.2, 0.0, 0.0, 0.0, 0.0, 0.0]
  P0: [4.0, 4.0, 1e-27, 2.25, 0.25, 0.25, 1e-27, 0.04]
  Q: [1e-8, 1e-8, 1e-14, 1e-8, 4e-4, 4e-4, 1e-27, 1e-5]
  R: [0.49, 0.49, 0.49, 0.0002099601]
  N: 5
  nominal_dt_s: 0.016666666666666666
  missed_detection: predict_only
  init: first_measurement   # and after a long miss it starts over from the next one, not from x0
