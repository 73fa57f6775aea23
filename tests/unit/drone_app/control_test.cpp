#include <gtest/gtest.h>

#include <random>

#include "common/quaternion.hpp"
#include "drone_app/control/quadrotor_control.hpp"
#include "rigid_body_plant.hpp"

namespace alight::drone_app::control {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

using testing::Plant;

double angle(const Quaterniond& a, const Quaterniond& b) { return 2 * std::acos(std::min(1.0, std::abs(a.dot(b)))); }

TEST(DesiredTilt, ThePapersFormula) {
  const Vector3d b(0, 0, -1);
  EXPECT_LT(angle(desired_tilt(b, Vector3d(0, 0, -3)), Quaterniond::Identity()), 1e-12);  // u parallel to b
  const Quaterniond flip = desired_tilt(b, Vector3d(0, 0, 2));  // antiparallel
  EXPECT_LT((flip * b + b).norm(), 1e-9);
  EXPECT_NEAR(flip.w(), 0, 1e-9);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 500; ++i) {
    const Vector3d u(n(rng), n(rng), n(rng));
    const Quaterniond q = desired_tilt(b, u);
    EXPECT_LT((q * b - u.normalized()).norm(), 1e-9);
    EXPECT_NEAR(q.vec().dot(b), 0, 1e-9);  // shortest: no twist about b
  }
  EXPECT_LT(angle(desired_tilt(b, Vector3d::Zero()), Quaterniond::Identity()), 1e-12);
}

TEST(AttitudeLoop, ConvergesFromAGridOfStartsIncludingAntipodalOnes) {
  const AttitudeGains gains;
  std::vector<Quaterniond> starts;
  for (double r : {-3.0, -1.5, 0.0, 1.5, 3.0}) {
    for (double pi : {-1.4, 0.0, 1.4}) {
      for (double y : {-3.1, 0.0, 2.0}) {
        const Quaterniond q = common::from_yaw(y) * Quaterniond(Eigen::AngleAxisd(pi, Vector3d::UnitY())) *
                              Quaterniond(Eigen::AngleAxisd(r, Vector3d::UnitX()));
        starts.push_back(q);
        starts.push_back(Quaterniond(-q.w(), -q.x(), -q.y(), -q.z()));  // the same attitude, antipodal
      }
    }
  }
  const std::vector<Quaterniond> goals = {Quaterniond::Identity(), common::from_yaw(1.0),
                                          Quaterniond(Eigen::AngleAxisd(0.3, Vector3d(1, 1, 0).normalized()))};
  for (const auto& goal : goals) {
    for (const auto& start : starts) {
      Plant plant;
      plant.q = start;
      double max_rate = 0;
      for (int k = 0; k < 4000; ++k) {
        plant.step(0, attitude_torque(plant.q, goal, plant.w, gains), 1e-3);
        max_rate = std::max(max_rate, plant.w.norm());
      }
      EXPECT_LT(angle(plant.q, goal), 1.0 * M_PI / 180) << "start " << start.coeffs().transpose();
      EXPECT_LT(plant.w.norm(), 0.01);
      EXPECT_LT(max_rate, 40.0);  // no wild spin: the short way round
    }
  }
}

TEST(AttitudeLoop, AntipodalGoalAsksForNoTurn) {
  const Quaterniond q = common::from_yaw(0.7);
  const Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_LT(attitude_torque(q, minus_q, Vector3d::Zero(), {}).norm(), 1e-12);
}

TEST(PositionLoop, SettlesAOneMetreStep) {
  const PositionGains pg;
  const AttitudeGains ag;
  for (const Vector3d& step : {Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(0, 0, -1)}) {
    Plant plant;
    double overshoot = 0, settle = -1;
    for (int k = 0; k < 8000; ++k) {
      const double t = k * 1e-3;
      const auto cmd = position_control(plant.p, plant.v, step, Vector3d::Zero(), 0.0, pg);
      plant.step(cmd.thrust_n, attitude_torque(plant.q, cmd.q_d, plant.w, ag), 1e-3);
      const double along = plant.p.dot(step);  // progress along the step (|step| = 1)
      overshoot = std::max(overshoot, along - 1.0);
      const bool inside = (plant.p - step).norm() < 0.05;
      if (inside && settle < 0) settle = t;
      if (!inside) settle = -1;
    }
    std::printf("1 m step along (%g %g %g): settles within 5 cm at %.2f s, overshoot %.1f cm\n", step.x(), step.y(),
                step.z(), settle, 100 * overshoot);
    EXPECT_GT(settle, 0);
    EXPECT_LT(settle, 3.0);
    EXPECT_LT(overshoot, 0.10);
    EXPECT_LT((plant.p - step).norm(), 0.01);
  }
}

TEST(PositionLoop, TiltAndThrustAreLimited) {
  PositionGains pg;
  const auto cmd = position_control(Vector3d::Zero(), Vector3d::Zero(), Vector3d(100, 0, 0), Vector3d::Zero(), 0, pg);
  EXPECT_TRUE(cmd.saturated);
  const Vector3d thrust_axis = cmd.q_d * Vector3d(0, 0, -1);
  EXPECT_NEAR(std::acos(-thrust_axis.z()), pg.max_tilt_rad, 1e-9);
  EXPECT_GT(thrust_axis.x(), 0);  // leaning towards the goal
  const auto climb = position_control(Vector3d::Zero(), Vector3d::Zero(), Vector3d(0, 0, -100), Vector3d::Zero(), 0, pg);
  EXPECT_NEAR(climb.thrust_n, pg.max_thrust_n, 1e-9);
  const auto dive = position_control(Vector3d::Zero(), Vector3d::Zero(), Vector3d(0, 0, 100), Vector3d::Zero(), 0, pg);
  EXPECT_NEAR(dive.thrust_n, pg.min_thrust_n, 1e-9);  // never a downward force
  // Heading: the desired attitude has the desired yaw, tilted or not.
  for (double psi : {-3.0, -1.0, 0.5, 2.5}) {
    const auto c = position_control(Vector3d::Zero(), Vector3d::Zero(), Vector3d(0.2, 0.1, 0), Vector3d::Zero(), psi, pg);
    EXPECT_NEAR(common::wrap_angle(common::yaw_of(c.q_d) - psi), 0, 0.01);
  }
}

TEST(Mixer, HoverAndPureTorques) {
  const MixerParams p;
  const Mixer mixer(p);
  const auto hover = mixer.mix(4.12, Vector3d::Zero());
  for (double f : hover.motor_n) EXPECT_NEAR(f, 1.03, 1e-12);
  EXPECT_FALSE(hover.saturated);
  const auto roll = mixer.mix(4.12, Vector3d(0.05, 0, 0));
  EXPECT_NEAR(roll.achieved[1], 0.05, 1e-12);
  EXPECT_NEAR(roll.achieved[0], 4.12, 1e-12);
  // Positive roll (right side down) lifts the left motors (1 and 4).
  EXPECT_GT(roll.motor_n[0], roll.motor_n[1]);
  EXPECT_GT(roll.motor_n[3], roll.motor_n[2]);
}

TEST(Mixer, SaturationKeepsAttitudeAuthorityFirst) {
  const MixerParams p;
  const Mixer mixer(p);
  // Full throttle plus a roll correction: the collective gives way, the roll torque is kept.
  const auto a = mixer.mix(4 * p.max_motor_n, Vector3d(0.08, 0, 0));
  EXPECT_TRUE(a.saturated);
  EXPECT_NEAR(a.achieved[1], 0.08, 1e-9);
  EXPECT_LT(a.achieved[0], 4 * p.max_motor_n);
  // Idle plus a pitch correction: the same at the bottom of the range.
  const auto b = mixer.mix(0.0, Vector3d(0, 0.05, 0));
  EXPECT_NEAR(b.achieved[2], 0.05, 1e-9);
  // A yaw demand that does not fit with the roll one: yaw is cut, roll is kept.
  const auto c = mixer.mix(3.5, Vector3d(0.15, 0, 0.05));
  EXPECT_NEAR(c.achieved[1], 0.15, 1e-9);
  EXPECT_LT(std::abs(c.achieved[3]), 0.05);
  // More roll and pitch than the motors can give: both scale down together, direction kept.
  const auto d = mixer.mix(3.5, Vector3d(1.0, 0.5, 0));
  EXPECT_NEAR(d.achieved[1] / d.achieved[2], 2.0, 1e-6);
  // Whatever is asked, every motor stays in its range.
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 2000; ++i) {
    const auto r = mixer.mix(8 * (u(rng) + 1), Vector3d(0.5 * u(rng), 0.5 * u(rng), 0.2 * u(rng)));
    for (double f : r.motor_n) {
      EXPECT_GE(f, p.min_motor_n);
      EXPECT_LE(f, p.max_motor_n);
    }
  }
}

}  // namespace
}  // namespace alight::drone_app::control

#include "common/config.hpp"
#include "drone_app/control/control_params.hpp"

namespace alight::drone_app::control {
namespace {

TEST(ControlConfig, ShippedFileLoadsAndBadValuesAreNamed) {
  auto cfg = common::Config::from_file(std::string(ALIGHT_CONFIG_DIR) + "/drone_ardrone2.yaml");
  const auto c = to_config(cfg.get(control_param_table()));
  cfg.check_all_used();
  EXPECT_EQ(c.loop_rate_hz, 200);
  EXPECT_EQ(c.position.kx, Eigen::Vector3d(4, 4, 6));
  EXPECT_EQ(c.mixer.max_motor_n, 1.75);
  auto weak = common::Config::from_string("control:\n  max_thrust_n: 3.0\n", "d.yaml");
  try {
    weak.get(control_param_table());
    FAIL();
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot hover"), std::string::npos) << e.what();
  }
  auto bad = common::Config::from_string("control:\n  kx: [1, 2]\n", "d.yaml");
  EXPECT_THROW(bad.get(control_param_table()), common::ConfigError);
}

}  // namespace
}  // namespace alight::drone_app::control
