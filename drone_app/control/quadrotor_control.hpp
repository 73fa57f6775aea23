#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

// The quaternion controller of Cariño, Abaunza and Castillo (ICUAS 2015), as the paper
// gives it. Pure functions of the state: no time, threads or I/O. World frame
// x forward, y right, z down; body frame forward-right-down; the rotors push along body -z.
namespace alight::drone_app::control {

struct AttitudeGains {
  Eigen::Vector3d k_eta = Eigen::Vector3d(0.56, 0.56, 0.17);     // N m per rad of error
  Eigen::Vector3d k_omega = Eigen::Vector3d(0.06, 0.06, 0.046);  // N m per rad/s
};

// tau = -2 K_eta ln(q_e) - K_omega Omega, q_e = q_d* (x) q taken the short way round (its
// scalar part made >= 0, so an antipodal q_d asks for no turn at all). Body frame, N m.
Eigen::Vector3d attitude_torque(const Eigen::Quaterniond& q_world_body,
                                const Eigen::Quaterniond& q_d, const Eigen::Vector3d& omega_body,
                                const AttitudeGains& gains);

struct PositionGains {
  Eigen::Vector3d kx = Eigen::Vector3d(4.0, 4.0, 6.0);  // (m/s^2) per m
  Eigen::Vector3d kv = Eigen::Vector3d(3.6, 3.6, 4.4);  // (m/s^2) per m/s
  double mass_kg = 0.42;
  double gravity = 9.81;
  double max_tilt_rad = 0.35;  // 20 degrees
  double min_thrust_n = 0.5;   // keeps some authority when falling
  double max_thrust_n = 7.0;
};

struct ThrustCommand {
  double thrust_n = 0;  // along body -z
  Eigen::Quaterniond q_d = Eigen::Quaterniond::Identity();
  bool saturated = false;  // tilt or thrust was limited
};

// u = -Kx e - Kv de with e = p - p_d, plus gravity compensation, as a force in the world frame;
// limited in tilt (about the vertical) and in magnitude; then the attitude that points the
// thrust axis along it by the paper's shortest arc q'_d = (b.u + |u|, b x u), normalised, and
// turned about the thrust axis to the desired heading psi_d. a_i, an acceleration added to the
// feedback, is the caller's integral of the error (zero: the paper's law).
ThrustCommand position_control(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                               const Eigen::Vector3d& p_d, const Eigen::Vector3d& v_d, double psi_d,
                               const PositionGains& gains,
                               const Eigen::Vector3d& a_i = Eigen::Vector3d::Zero());

// The paper's formula on its own: the rotation taking unit b onto the direction of u (any
// length). u parallel to b gives the identity; u antiparallel to b a half turn about an axis
// orthogonal to b.
Eigen::Quaterniond desired_tilt(const Eigen::Vector3d& b, const Eigen::Vector3d& u);

// The AR.Drone 2's X layout: motor 1 front-left, 2 front-right, 3 rear-right, 4 rear-left, each
// `arm_m` from the centre on the diagonals; rotors 1 and 3 turn one way, 2 and 4 the other.
struct MixerParams {
  double arm_m = 0.1785;
  double yaw_per_thrust_m = 0.0107;  // reaction torque per newton of thrust
  double min_motor_n = 0.0;
  double max_motor_n = 1.75;
};

struct MixerOutput {
  std::array<double, 4> motor_n{};  // thrust of each motor, N
  bool saturated = false;
  Eigen::Vector4d achieved = Eigen::Vector4d::Zero();  // [T tau_x tau_y tau_z] actually produced
};

// Motor thrusts for a total thrust and body torques. When they do not fit in the motors'
// range, attitude comes first: the collective thrust gives way, then yaw torque, then roll and
// pitch scale down together, so the drone keeps its attitude authority. The allocation is
// inverted once, at construction; mix() allocates nothing.
class Mixer {
 public:
  explicit Mixer(const MixerParams& params);
  MixerOutput mix(double thrust_n, const Eigen::Vector3d& torque) const;

 private:
  // Motor thrusts for these torques with the collective closest to thrust_n that fits; false
  // when the torques alone do not fit.
  bool fit(double thrust_n, const Eigen::Vector3d& torque, Eigen::Vector4d& motors) const;

  MixerParams p_;
  Eigen::Matrix4d M_;  // [T tau_x tau_y tau_z] = M f
  Eigen::Matrix4d Minv_;
};

}  // namespace alight::drone_app::control
