// Closed-loop flights of FlightCore on the rigid-body plant: the whole mission, from the start
// command to motors off on the platform, with a perfect ground station (the target's state as
// the estimator would give it), and the failsafes.
#include <gtest/gtest.h>

#include "drone_app/flight_core.hpp"
#include "rigid_body_plant.hpp"

namespace alight::drone_app {
namespace {

using mission::State;

struct Flight {
  control::ControlConfig control;
  mission::Params mission;
  FlightParams flight;
  testing::Plant plant;
  FlightCore core{control, mission, flight};
  Eigen::Vector3d target{0.8, -0.4, -0.2};
  int64_t now_ns = 0;
  std::vector<std::pair<State, std::string>> log;
  bool link_up = true;
  double link_down_s = 0;
  bool detect = true;  // false: the marker is hidden
  int miss_every = 0;  // > 0: every so many frames the answer comes without a detection
  double sigma_m = 0.1;  // the filter's position sigma in the answers
  int frames = 0;
  FlightOutputs last;

  Flight() {
    plant.floor_z = 0;
    plant.platform_xy = target.head<2>();
    plant.platform_z = target.z();
    plant.p = Eigen::Vector3d(0, 0, 0);
  }

  // One 5 ms control cycle, the plant integrated at 1 kHz in between.
  void cycle(bool start = false, bool kill = false, bool abort = false) {
    FlightInputs in;
    in.now_ns = now_ns;
    in.imu = hal::ImuSample{now_ns, plant.w, plant.specific_force};
    in.pose = hal::PoseSample{now_ns, plant.p, plant.q, plant.v, true};
    in.altitude = hal::AltitudeSample{now_ns, plant.contact ? 0.0 : 0.5};
    in.link_up = link_up;
    in.link_down_s = link_down_s;
    in.start = start;
    in.kill = kill;
    in.abort = abort;
    // The ground station: it sees the marker when the drone is above the plate, 30 ms ago.
    const double h = target.z() - plant.p.z();
    if (link_up && detect && h > 0.05 && (plant.p.head<2>() - target.head<2>()).norm() < 0.6 * h + 0.2) {
      protocol::TargetState t;
      t.capture_time_ns = now_ns - 30'000'000;
      t.filter_valid = true;
      t.detected = miss_every == 0 || ++frames % miss_every != 0;
      t.predicted.head<3>() = target;
      t.prediction_horizon_s = 5.0 / 60;
      t.covariance_diag.setConstant(sigma_m * sigma_m);
      in.target = t;
      in.target_received_ns = now_ns;
    } else if (last_target) {
      in.target = *last_target;  // the last answer again: it ages, and stops being fresh
    }
    if (in.target) last_target = in.target;
    last = core.step(in, 0.005);
    if (last.transition) log.emplace_back(last.transition->to, std::string(last.transition->reason));
    for (int k = 0; k < 5; ++k) {
      if (last.motors_on) {
        plant.step_motors(last.motor_n, control.mixer.arm_m, control.mixer.yaw_per_thrust_m, 0.001);
      } else {
        plant.step(0, Eigen::Vector3d::Zero(), 0.001);
      }
    }
    now_ns += 5'000'000;
  }
  std::optional<protocol::TargetState> last_target;
  void run_for(double s) {
    for (int k = 0; k < static_cast<int>(s / 0.005); ++k) cycle();
  }
  std::vector<State> states() const {
    std::vector<State> s;
    for (const auto& [st, r] : log) s.push_back(st);
    return s;
  }
};

TEST(FlightCore, LandsOnTheTarget) {
  Flight f;
  f.cycle(true);
  f.run_for(60);
  const std::vector<State> want = {State::kArmed, State::kTakingOff, State::kHover, State::kAlign,
                                   State::kDescend, State::kTouchdown, State::kLanded};
  EXPECT_EQ(f.states(), want);
  for (const auto& [s, r] : f.log) std::printf("-> %s: %s\n", std::string(mission::name(s)).c_str(), r.c_str());
  EXPECT_EQ(f.core.state(), State::kLanded);
  EXPECT_FALSE(f.last.motors_on);
  EXPECT_TRUE(f.plant.contact);
  EXPECT_NEAR(f.plant.p.z(), f.target.z(), 1e-9);  // on the platform, not the floor
  const double err = (f.plant.p.head<2>() - f.target.head<2>()).norm();
  std::printf("touchdown error %.1f cm\n", 100 * err);
  EXPECT_LT(err, 0.05);
}

TEST(FlightCore, AnAnswerWithoutTheMarkerIsNotALostTarget) {
  // The ground station answers every frame; every other one without a detection. Freshness is
  // the age of the newest detection, so the landing goes on as if nothing were missing.
  Flight f;
  f.miss_every = 2;
  f.cycle(true);
  f.run_for(60);
  for (const auto& [s, r] : f.log) EXPECT_NE(s, State::kTargetLost) << r;
  EXPECT_EQ(f.core.state(), State::kLanded);
  EXPECT_LT((f.plant.p.head<2>() - f.target.head<2>()).norm(), 0.05);
}

TEST(FlightCore, AnUncertainPredictionIsNotFlownTo) {
  // A filter that has just started (sigma 1 m): the drone sees the marker and aligns, but
  // holds where it is rather than flying to the filter's guess.
  Flight f;
  f.sigma_m = 1.0;
  f.cycle(true);
  f.run_for(20);
  EXPECT_EQ(f.core.state(), State::kAlign);
  EXPECT_LT(f.plant.p.head<2>().norm(), 0.05);  // still over the take-off point
  f.sigma_m = 0.1;  // the filter converges: now it goes and lands
  f.run_for(40);
  EXPECT_EQ(f.core.state(), State::kLanded);
}

TEST(FlightCore, TheDescentWaitsWhileTheDroneIsOffTheTarget) {
  Flight f;
  f.cycle(true);
  for (int k = 0; k < 12000 && f.core.state() != State::kDescend; ++k) f.cycle();
  ASSERT_EQ(f.core.state(), State::kDescend);
  f.run_for(1.0);
  // The target jumps 30 cm aside: the setpoint height stays while the drone catches up.
  f.target.y() += 0.3;
  f.plant.platform_xy = f.target.head<2>();
  f.cycle();
  const double z_d = f.last.p_d.z();
  for (int k = 0; k < 20; ++k) {
    f.cycle();
    EXPECT_DOUBLE_EQ(f.last.p_d.z(), z_d) << "cycle " << k;
  }
  f.run_for(30);
  EXPECT_EQ(f.core.state(), State::kLanded);
  EXPECT_LT((f.plant.p.head<2>() - f.target.head<2>()).norm(), 0.05);
}

TEST(FlightCore, TrackOnMocapFollowsTheFreshPlatformPoseOnly) {
  FlightCore core(control::ControlConfig{}, mission::Params{}, FlightParams{});
  FlightInputs in;
  in.now_ns = 10'000'000'000;
  in.imu = hal::ImuSample{in.now_ns, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -9.81)};
  in.pose = hal::PoseSample{in.now_ns, Eigen::Vector3d(0, 0, -1.5), Eigen::Quaterniond::Identity(),
                            Eigen::Vector3d::Zero(), true};
  in.moving_platform = true;
  in.start = true;
  in.target_mocap = TargetMocap{in.now_ns, Eigen::Vector4d(0.4, -0.3, -0.2, 0), Eigen::Vector2d(0.15, 0)};
  // Idle -> Armed -> TakingOff -> Hover (at altitude already) -> TrackOnMocap.
  for (int k = 0; k < 4 && core.state() != State::kTrackOnMocap; ++k) {
    core.step(in, 0.005);
    in.start = false;
  }
  ASSERT_EQ(core.state(), State::kTrackOnMocap);
  auto out = core.step(in, 0.005);
  EXPECT_DOUBLE_EQ(out.p_d.x(), 0.4);
  EXPECT_DOUBLE_EQ(out.p_d.y(), -0.3);
  // The same sample 0.5 s later is stale (mocap_timeout_s 0.2): the drone holds.
  in.now_ns += 500'000'000;
  in.pose->time_ns = in.now_ns;
  out = core.step(in, 0.005);
  EXPECT_DOUBLE_EQ(out.p_d.x(), 0.0);
  EXPECT_DOUBLE_EQ(out.p_d.y(), 0.0);
}

TEST(FlightCore, KillStopsTheMotorsAtOnce) {
  Flight f;
  f.cycle(true);
  f.run_for(8);
  ASSERT_NE(f.core.state(), State::kIdle);
  ASSERT_TRUE(f.last.motors_on);
  f.cycle(false, true);
  EXPECT_EQ(f.core.state(), State::kKill);
  EXPECT_FALSE(f.last.motors_on);
}

TEST(FlightCore, LinkLostHoldsThenLandsInPlace) {
  Flight f;
  f.cycle(true);
  for (int k = 0; k < 12000 && f.core.state() != State::kDescend; ++k) f.cycle();
  ASSERT_EQ(f.core.state(), State::kDescend);
  f.run_for(1.0);
  const Eigen::Vector3d lost_at = f.plant.p;
  f.link_up = false;
  for (int k = 0; k < 200; ++k) {  // 1 s: holding
    f.link_down_s = k * 0.005;
    f.cycle();
  }
  EXPECT_EQ(f.core.state(), State::kLinkLost);
  EXPECT_LT((f.plant.p - lost_at).norm(), 0.05);
  for (int k = 200; k < 200 * 20; ++k) {
    f.link_down_s = k * 0.005;
    f.cycle();
  }
  EXPECT_EQ(f.core.state(), State::kLanded);
  EXPECT_TRUE(f.plant.contact);
  EXPECT_FALSE(f.last.motors_on);
}

TEST(FlightCore, AbortHoldsThenLandsInPlace) {
  Flight f;
  f.cycle(true);
  f.run_for(8);
  f.cycle(false, false, true);
  EXPECT_EQ(f.core.state(), State::kAbort);
  f.run_for(20);
  EXPECT_EQ(f.core.state(), State::kLanded);
  EXPECT_FALSE(f.last.motors_on);
}

}  // namespace
}  // namespace alight::drone_app
