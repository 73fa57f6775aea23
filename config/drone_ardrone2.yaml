# Parrot AR.Drone 2.0 (indoor hull) control configuration. Masses and inertia are public
# figures for the airframe, not a measurement of a particular drone: weigh yours.
# `drone_app --help-params` lists every key with its unit and range.
control:
  loop_rate_hz: 200
  mass_kg: 0.42
  gravity: 9.81
  max_tilt_rad: 0.35        # 20 degrees
  min_thrust_n: 0.5
  max_thrust_n: 7.0
  kx: [4.0, 4.0, 6.0]       # position loop: natural frequency 2 rad/s horizontally
  kv: [3.6, 3.6, 4.4]       # damping ratio 0.9
  k_eta: [0.56, 0.56, 0.17] # attitude loop: about 15 rad/s in roll and pitch, 6 in yaw
  k_omega: [0.06, 0.06, 0.046]
  arm_m: 0.1785
  yaw_per_thrust_m: 0.0107
  min_motor_n: 0.0
  max_motor_n: 1.75
  estimator_kp: 1.5
  estimator_ki: 0.2
  estimator_max_bias: 0.2
  attitude_from_mocap: false
