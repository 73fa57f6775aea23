#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <random>

// The simulated airframe: a rigid quadrotor with first-order motors, linear drag and contact
// with whatever surface lies under it, integrated with fixed-step RK4 (pure: no clocks).
namespace alight::sim {

struct QuadrotorParams {
  double mass_kg = 0.42;  // AR.Drone 2.0 with the indoor hull
  Eigen::Vector3d inertia = Eigen::Vector3d(2.24e-3, 2.99e-3, 4.80e-3);  // kg m^2, body axes
  double arm_m = 0.1785;             // centre to each motor
  double yaw_per_thrust_m = 0.0107;  // rotor reaction torque per newton of thrust
  double motor_tau_s = 0.03;         // first-order lag of each motor's thrust
  double max_motor_n = 1.75;
  Eigen::Vector3d drag = Eigen::Vector3d(0.15, 0.15, 0.25);  // N per m/s of airspeed, body axes
  double gravity = 9.81;
};

// What the drone can touch below it: a horizontal surface at height z (world, down) moving
// with velocity v and turning at yaw_rate (a platform), or the still floor.
struct Surface {
  double z = 0;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  double yaw_rate = 0;
  bool platform = false;
};

// The air around the drone this step: the wind it flies in (its drag acts on the airspeed) and
// what multiplies its motors' thrust (the ground effect).
struct Air {
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();  // world, m/s
  double thrust_gain = 1;
};

struct QuadrotorState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // world, m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // world, m/s
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // body to world
  Eigen::Vector3d w = Eigen::Vector3d::Zero();  // body rates, rad/s
  std::array<double, 4> motor_n{};              // thrust each motor produces now
};

struct ContactEvent {
  bool touched_down = false;  // this step went from flight to resting on a surface
  bool on_platform = false;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // relative to the surface, at impact
};

class Quadrotor {
 public:
  // A start at z >= 0 rests on the floor; above it, the drone is flying.
  explicit Quadrotor(const QuadrotorParams& p, const QuadrotorState& start = {});

  // Advances by dt with the motors commanded to `command_n` (N each; clamped to [0, max]).
  // Motors are in the AR.Drone's order: front-left, front-right, rear-right, rear-left;
  // front-left and rear-right spin so that their reaction torque is positive yaw.
  ContactEvent step(const std::array<double, 4>& command_n, double dt, const Surface& below,
                    const Air& air = {});

  const QuadrotorState& state() const { return s_; }
  bool resting() const { return resting_; }
  // What an ideal accelerometer reads now: specific force in the body frame.
  Eigen::Vector3d specific_force() const { return specific_force_; }
  const QuadrotorParams& params() const { return p_; }

 private:
  struct Deriv {
    Eigen::Vector3d dp, dv, dw;
    Eigen::Vector3d omega;  // for the attitude: q' = q (0, w/2)
    std::array<double, 4> dmotor;
  };
  Deriv derivative(const QuadrotorState& s, const std::array<double, 4>& cmd, const Air& air) const;
  Eigen::Vector3d force_world(const QuadrotorState& s, const Air& air) const;

  QuadrotorParams p_;
  QuadrotorState s_;
  bool resting_;  // on a surface, carried by it; a start at z >= 0 is on the floor
  Eigen::Vector3d specific_force_;
};

// A MEMS IMU: white noise on each axis plus a bias that random-walks, seeded.
struct ImuParams {
  double gyro_noise_rad_s = 0.004;     // per sample, 1 sigma
  double accel_noise_mps2 = 0.04;
  double gyro_bias_rad_s = 0.01;       // initial bias, 1 sigma per axis
  double gyro_bias_walk = 0.0005;      // rad/s per sqrt(s)
  double accel_bias_mps2 = 0.05;
  double accel_bias_walk = 0.002;      // m/s^2 per sqrt(s)
};

class ImuModel {
 public:
  ImuModel(const ImuParams& p, uint32_t seed);
  // A sample of the true rates and specific force, dt after the previous one.
  void sample(const Eigen::Vector3d& w, const Eigen::Vector3d& f, double dt, Eigen::Vector3d& gyro, Eigen::Vector3d& accel);

 private:
  Eigen::Vector3d gauss3(double sigma);
  ImuParams p_;
  std::mt19937 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
  Eigen::Vector3d gyro_bias_, accel_bias_;
};

}  // namespace alight::sim
