# Not the paper's: kf_agile.yaml's filter with a motion model that turns. Its horizontal
# velocity turns with omega (a coordinated turn, an extended Kalman filter), so that a platform
# on a curve is predicted along the curve, where the constant-velocity model runs off along
# its tangent and trails by v omega t^2 / 2 at t ahead. omega is measured through the heading,
# so its process noise is what lets the turn rate change; the velocity's may be smaller than
# agile's, which only its random walk let turn.
kf:
  model: coordinated_turn
  x0: [-0.5, -0.5, -0.2, 0.0, 0.0, 0.0, 0.0, 0.0]
  P0: [4.0, 4.0, 1e-27, 2.25, 0.25, 0.25, 1e-27, 0.04]
  Q: [1e-8, 1e-8, 1e-14, 1e-8, 1e-4, 1e-4, 1e-27, 4e-5]
  R: [0.49, 0.49, 0.49, 0.0002099601]
  N: 5
  nominal_dt_s: 0.016666666666666666
  missed_detection: predict_only
  init: first_measurement
