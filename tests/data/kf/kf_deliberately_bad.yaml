# A filter preset made bad on purpose, for the tuning test: the velocity is held at zero (no
# initial uncertainty, no process noise), the measurements are distrusted (R of 4 m^2) and a
# missed frame reuses the last measurement. On a moving platform it trails the target.
kf:
  x0: [-0.5, -0.5, -0.2, 0.0, 0.0, 0.0, 0.0, 0.0]
  P0: [4.0, 4.0, 1e-27, 2.25, 1e-27, 1e-27, 1e-27, 0.04]
  Q: [1e-14, 1e-14, 1e-14, 1e-8, 1e-27, 1e-27, 1e-27, 1e-5]
  R: [4.0, 4.0, 4.0, 0.0002099601]
  N: 1
  nominal_dt_s: 0.016666666666666666
  missed_detection: hold_last
