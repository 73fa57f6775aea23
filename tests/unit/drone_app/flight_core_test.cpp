// Closed-loop flights of FlightCore on the rigid-body plant: the whole mission, from the start
// command to motors off on the platform, with a perfect ground station (the target's state as
// the estimator would give it), and the failsafes.
#include "drone_app/flight_core.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <limits>

#include "common/quaternion.hpp"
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
  Eigen::Vector2d target_v = Eigen::Vector2d::Zero();  // the platform drives at this, m/s
  int64_t now_ns = 0;
  std::vector<std::pair<State, std::string>> log;
  bool link_up = true;
  double link_down_s = 0;
  bool detect = true;  // false: the marker is hidden
  bool platform_mocap = false;  // true: a moving platform, its mocap pose where the target is
  int miss_every = 0;  // > 0: every so many frames the answer comes without a detection
  double sigma_m = 0.1;  // the filter's position sigma in the answers
  int frames = 0;
  FlightOutputs last;
  // A sonar like the AR.Drone 2's instead of the two-valued stand-in: echoes at 25 Hz of the
  // height over what is below, none at all below sonar_dead_below_m (the last one stays, with
  // its old stamp, as the navboard's view keeps it).
  bool real_sonar = false;
  double sonar_dead_below_m = 0;
  std::optional<hal::AltitudeSample> echo;
  bool mocap = true;  // false: the last pose stays as it was, stamped when it came
  std::optional<hal::PoseSample> pose;
  double touchdown_speed = 0;  // the fastest vertical speed at a contact
  // > 0: the ground effect over the plate, as the simulator has it (Cheeseman and Bennett's
  // 1 / (1 - (R / 4z)^2) for rotors of this radius), which the accelerometer feels.
  double rotor_radius_m = 0;
  std::function<void(FlightInputs&, double& dt)> corrupt;  // applied to each cycle's inputs
  Eigen::Vector3d mean_specific_force = Eigen::Vector3d(0, 0, -9.81);

  Flight() {
    plant.floor_z = 0;
    plant.platform_xy = target.head<2>();
    plant.platform_z = target.z();
    plant.p = Eigen::Vector3d(0, 0, 0);
  }

  // One 5 ms control cycle, the plant integrated at 1 kHz in between.
  void cycle(bool start = false, bool kill = false, bool abort = false) {
    target.head<2>() += 0.005 * target_v;
    plant.platform_xy = target.head<2>();
    FlightInputs in;
    in.now_ns = now_ns;
    in.imu = hal::ImuSample{now_ns, plant.w, mean_specific_force};
    if (mocap || !pose) pose = hal::PoseSample{now_ns, plant.p, plant.q, plant.v, true};
    in.pose = pose;
    if (!real_sonar) {
      in.altitude = hal::AltitudeSample{now_ns, plant.contact ? 0.0 : 0.5};
    } else {
      const bool over_platform = (plant.p.head<2>() - plant.platform_xy).cwiseAbs().maxCoeff() < plant.platform_half_m;
      const double h = (over_platform ? std::min(plant.platform_z, plant.floor_z) : plant.floor_z) - plant.p.z();
      if (now_ns % 40'000'000 == 0 && h >= sonar_dead_below_m) echo = hal::AltitudeSample{now_ns, h};
      in.altitude = echo;
    }
    in.link_up = link_up;
    in.link_down_s = link_down_s;
    if (platform_mocap) {
      in.moving_platform = true;
      in.target_mocap =
          TargetMocap{now_ns, Eigen::Vector4d(target.x(), target.y(), target.z(), 0), target_v};
    }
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
      // The N-step prediction: where the platform is 5 frames after the capture.
      t.prediction_horizon_s = 5.0 / 60;
      t.predicted.head<3>() = target;
      t.predicted.head<2>() += (t.prediction_horizon_s - 0.030) * target_v;
      t.predicted.segment<2>(4) = target_v;
      t.covariance_diag.setConstant(sigma_m * sigma_m);
      in.target = t;
      in.target_received_ns = now_ns;
    } else if (last_target) {
      in.target = *last_target;  // the last answer again: it ages, and stops being fresh
    }
    if (in.target) last_target = in.target;
    double dt = 0.005;
    if (corrupt) corrupt(in, dt);
    last = core.step(in, dt);
    if (last.transition) log.emplace_back(last.transition->to, std::string(last.transition->reason));
    Eigen::Vector3d force_sum = Eigen::Vector3d::Zero();
    for (int k = 0; k < 5; ++k) {
      const bool was_in_air = !plant.contact;
      const double vz = plant.v.z();
      const Eigen::Vector3d v_before = plant.v;
      if (last.motors_on) {
        std::array<double, 4> lift = last.motor_n;
        if (rotor_radius_m > 0) {
          const double z = std::max(plant.platform_z - plant.p.z(), rotor_radius_m / 2);
          const double r = rotor_radius_m / (4 * z);
          for (auto& n : lift) n /= 1 - r * r;
        }
        plant.step_motors(lift, control.mixer.arm_m, control.mixer.yaw_per_thrust_m, 0.001);
      } else {
        plant.step(0, Eigen::Vector3d::Zero(), 0.001);
      }
      if (was_in_air && plant.contact) touchdown_speed = std::max(touchdown_speed, vz);
      // The stop on contact is an acceleration too, which an accelerometer feels.
      const Eigen::Vector3d stop = plant.contact ? Eigen::Vector3d(-(plant.v - v_before) / 0.001) : Eigen::Vector3d::Zero();
      force_sum += plant.specific_force - (was_in_air ? plant.q.conjugate() * stop : Eigen::Vector3d::Zero());
    }
    mean_specific_force = force_sum / 5;  // as the IMU averages its samples over a cycle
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

// Low over the plate a few centimetres off is near the image's edge though well inside
// descent_pause_error_m: with descent_pause_view_deg at 20, the descent slows from 10 degrees
// off the camera's axis and waits past 20.
TEST(FlightCore, TheDescentSlowsAndWaitsAsTheMarkerNearsTheImagesEdge) {
  Flight f;
  f.flight.descent_pause_view_deg = 20;
  f.core = FlightCore(f.control, f.mission, f.flight);
  f.cycle(true);
  for (int k = 0;
       k < 20000 && !(f.core.state() == State::kDescend && f.target.z() - f.plant.p.z() < 0.30);
       ++k)
    f.cycle();
  ASSERT_EQ(f.core.state(), State::kDescend);
  const double rate_step = f.flight.descent_rate_mps * 0.005;
  // The setpoint's fall over one cycle after the target moves `aside`, along y, from right below.
  const auto fall_with_target_aside = [&](double aside) {
    f.target.y() = f.plant.p.y() + aside;
    f.target.x() = f.plant.p.x();
    f.plant.platform_xy = f.target.head<2>();
    f.cycle();
    const double z0 = f.last.p_d.z();
    f.cycle();
    return f.last.p_d.z() - z0;
  };
  const double h = f.target.z() - f.plant.p.z();
  EXPECT_NEAR(fall_with_target_aside(h * std::tan(3 * common::kRadPerDeg)), rate_step, 1e-9);
  // At 15 degrees off, half way from 10 to 20: half the rate.
  EXPECT_NEAR(fall_with_target_aside(h * std::tan(15 * common::kRadPerDeg)), 0.5 * rate_step,
              0.05 * rate_step);
  // Past 20 degrees (about 11 cm at this height, under the 15 cm pause): it waits, cycle after
  // cycle.
  const double aside = h * std::tan(21 * common::kRadPerDeg);
  ASSERT_LT(aside, f.flight.descent_pause_error_m);
  f.target.y() = f.plant.p.y() + aside;
  f.plant.platform_xy = f.target.head<2>();
  f.cycle();
  const double z_d = f.last.p_d.z();
  for (int k = 0; k < 10; ++k) {
    f.cycle();
    EXPECT_DOUBLE_EQ(f.last.p_d.z(), z_d) << "cycle " << k;
  }
  f.run_for(30);
  EXPECT_EQ(f.core.state(), State::kLanded);
  EXPECT_LT((f.plant.p.head<2>() - f.target.head<2>()).norm(), 0.05);
}

// A steady push of 1 m/s^2 along x (a draught, or a mocap body defined some degrees off the
// airframe's; the accelerometer does not feel it) holds the paper's law 13 cm off its aim, and
// it lands there (inside the descent's 15 cm pause). With integral action the offset goes and
// it lands on the target.
TEST(FlightCore, IntegralActionTakesOutASteadyPush) {
  for (const double ki : {0.0, 2.0}) {
    Flight f;
    f.flight.position_ki = ki;
    f.core = FlightCore(f.control, f.mission, f.flight);
    f.plant.push = Eigen::Vector3d(1.0, 0, 0);
    f.cycle(true);
    f.run_for(60);
    EXPECT_EQ(f.core.state(), State::kLanded) << "ki " << ki;
    const double off = (f.plant.p.head<2>() - f.target.head<2>()).norm();
    std::printf("ki %.1f: landed %.1f cm off the target\n", ki, 100 * off);
    if (ki == 0) {
      EXPECT_GT(off, 0.10);
    } else {
      EXPECT_LT(off, 0.02);
    }
  }
}

// The marker moved 0.5 m while the drone aligns over it (a platform set down elsewhere): the
// drone flies over, and its integral grows only in the last 0.2 m, not on the whole crossing's
// error, which is the chase's and not a push's. Grown all the way (the zone opened wide) it
// carries the drone 16 cm past the new aim; within the zone, 5 cm (the paper's law, which has
// no integral, stops on it).
TEST(FlightCore, TheIntegralDoesNotGrowOnTheWayToANewAim) {
  const auto overshoot = [](double ki, double zone_m) {
    Flight f;
    f.flight.position_ki = ki;
    f.flight.position_integral_zone_m = zone_m;
    f.core = FlightCore(f.control, f.mission, f.flight);
    f.cycle(true);
    for (int k = 0; k < 12000 && f.core.state() != State::kAlign; ++k) f.cycle();
    EXPECT_EQ(f.core.state(), State::kAlign);
    f.run_for(0.5);
    f.target.x() += 0.5;
    f.plant.platform_xy = f.target.head<2>();
    double past = 0;
    for (int k = 0; k < 800; ++k) {
      f.cycle();
      past = std::max(past, f.plant.p.x() - f.target.x());
    }
    return past;
  };
  const double paper = overshoot(0, 0.2), zoned = overshoot(2, 0.2), open = overshoot(2, 100);
  std::printf(
      "past the new aim: %.1f cm on the paper's law, %.1f cm with the integral, %.1f cm "
      "with it grown all the way\n",
      100 * paper, 100 * zoned, 100 * open);
  EXPECT_LT(paper, 0.01);
  EXPECT_LT(zoned, 0.06);
  EXPECT_LT(zoned, open / 2);
}

// A platform driving at 0.4 m/s, answered 30 ms after each capture with the prediction 83 ms
// after it: the aim the paper's law flies to leads the platform by 2 cm, and it lands there
// (this plant has no drag to trail by). The integral action aims at the platform as it is
// now, so it takes out that lead rather than holding the drone on it.
TEST(FlightCore, TheIntegralAimsAtThePlatformNowNotAtThePredictionsLead) {
  for (const double ki : {0.0, 2.0}) {
    Flight f;
    f.flight.position_ki = ki;
    f.core = FlightCore(f.control, f.mission, f.flight);
    f.target_v = Eigen::Vector2d(0.4, 0);
    f.platform_mocap = true;  // tracked on its mocap pose until the filter agrees with it
    f.cycle(true);
    for (int k = 0; k < 12000 && f.core.state() != State::kLanded; ++k) f.cycle();
    ASSERT_EQ(f.core.state(), State::kLanded) << "ki " << ki;
    const double ahead = f.plant.p.x() - f.target.x();
    std::printf("ki %.1f: landed %.1f cm ahead of the platform\n", ki, 100 * ahead);
    if (ki == 0) {
      EXPECT_NEAR(ahead, (5.0 / 60 - 0.030) * 0.4, 0.005);
    } else {
      EXPECT_NEAR(ahead, 0, 0.005);
    }
  }
}

// The marker lost in the descent over a moving platform: the search climbs over the platform's
// mocap pose as it drives away, not over where the marker was last seen.
TEST(FlightCore, ASearchFollowsAMovingPlatformOnItsMocap) {
  Flight f;
  f.platform_mocap = true;
  f.cycle(true);
  for (int k = 0; k < 12000 && f.core.state() != State::kDescend; ++k) f.cycle();
  ASSERT_EQ(f.core.state(), State::kDescend);
  f.detect = false;
  for (int k = 0; k < 12000 && f.core.state() != State::kSearch; ++k) f.cycle();
  ASSERT_EQ(f.core.state(), State::kSearch);
  const Eigen::Vector2d lost_at = f.target.head<2>();
  for (int k = 0; k < 300; ++k) {
    f.target.x() += 0.3 * 0.005;  // driving away at 0.3 m/s
    f.plant.platform_xy = f.target.head<2>();
    f.cycle();
    ASSERT_EQ(f.core.state(), State::kSearch) << "cycle " << k;
    EXPECT_NEAR(f.last.p_d.x(), f.target.x(), 1e-9) << "cycle " << k;
    EXPECT_NEAR(f.last.p_d.y(), f.target.y(), 1e-9) << "cycle " << k;
  }
  EXPECT_GT((f.target.head<2>() - lost_at).norm(), 0.4);
  EXPECT_LT((f.plant.p.head<2>() - f.target.head<2>()).norm(), 0.3) << "the drone did not follow";
}

// The marker 3 cm along the platform body's x and turned 1 degree about its z: for a body
// defined with z down (as the world's) and one with z up, turned 90 degrees in the world, the
// marker's centre and heading in the world; with no offset, the body's own pose.
TEST(TargetMocap, TheMarkersOffsetInThePlatformBodyMovesItsPositionAndHeading) {
  const TargetMarkerOffset marker{Eigen::Vector2d(0.03, 0.01), 1.0 * common::kRadPerDeg};
  const Eigen::Quaterniond turned(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond up =
      turned * Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d p(1, 2, -0.2);
  const auto down_body = to_target_mocap({5, p, turned, Eigen::Vector3d::Zero(), false}, marker);
  EXPECT_NEAR(down_body.pose.x(), 1 - 0.01, 1e-12);
  EXPECT_NEAR(down_body.pose.y(), 2 + 0.03, 1e-12);
  EXPECT_NEAR(down_body.pose[3], M_PI / 2 + 1.0 * common::kRadPerDeg, 1e-12);
  const auto up_body = to_target_mocap({5, p, up, Eigen::Vector3d::Zero(), false}, marker);
  EXPECT_NEAR(up_body.pose.x(), 1 + 0.01, 1e-12);
  EXPECT_NEAR(up_body.pose.y(), 2 + 0.03, 1e-12);
  EXPECT_NEAR(common::wrap_angle(up_body.pose[3] - common::yaw_of(up)), -1.0 * common::kRadPerDeg,
              1e-12);
  const auto plain = to_target_mocap({5, p, turned, Eigen::Vector3d::Zero(), false});
  EXPECT_EQ(plain.pose, Eigen::Vector4d(1, 2, -0.2, common::yaw_of(turned)));
  EXPECT_EQ(plain.time_ns, 5);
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

// Every number FlightCore takes, made NaN, infinite or absurd for a fifth of a second in
// flight: it never commands a non-finite, out-of-range or zero thrust while airborne.
TEST(FlightCore, NoBadInputNumberMakesItCommandAnythingButAFiniteThrust) {
  Flight base;
  base.cycle(true);
  for (int k = 0; k < 12000 && base.core.state() != State::kDescend; ++k) base.cycle();
  ASSERT_EQ(base.core.state(), State::kDescend);
  using In = FlightInputs;
  auto target = [](In& in) -> protocol::TargetState& {
    if (!in.target) in.target = protocol::TargetState{};
    return *in.target;
  };
  auto platform = [](In& in) -> TargetMocap& {
    if (!in.target_mocap) in.target_mocap = TargetMocap{in.now_ns, Eigen::Vector4d::Zero(), Eigen::Vector2d::Zero()};
    return *in.target_mocap;
  };
  std::vector<std::pair<std::string, std::function<void(In&, double&, double)>>> reals;
  for (int i = 0; i < 3; ++i) {
    const std::string a = std::to_string(i);
    reals.push_back({"imu.gyro" + a, [i](In& in, double&, double x) { in.imu->gyro[i] = x; }});
    reals.push_back({"imu.accel" + a, [i](In& in, double&, double x) { in.imu->accel[i] = x; }});
    reals.push_back({"pose.p" + a, [i](In& in, double&, double x) { in.pose->p_world_body[i] = x; }});
    reals.push_back({"pose.v" + a, [i](In& in, double&, double x) { in.pose->v_world_body[i] = x; }});
  }
  for (int i = 0; i < 4; ++i) {
    const std::string a = std::to_string(i);
    reals.push_back({"pose.q" + a, [i](In& in, double&, double x) { in.pose->q_world_body.coeffs()[i] = x; }});
    reals.push_back({"target.measured" + a, [&, i](In& in, double&, double x) { target(in).measured[i] = x; }});
    reals.push_back({"platform.pose" + a, [&, i](In& in, double&, double x) { platform(in).pose[i] = x; }});
  }
  for (int i = 0; i < 8; ++i) {
    const std::string a = std::to_string(i);
    reals.push_back({"target.filtered" + a, [&, i](In& in, double&, double x) { target(in).filtered[i] = x; }});
    reals.push_back({"target.predicted" + a, [&, i](In& in, double&, double x) { target(in).predicted[i] = x; }});
    reals.push_back({"target.covariance" + a, [&, i](In& in, double&, double x) { target(in).covariance_diag[i] = x; }});
  }
  for (int i = 0; i < 2; ++i) {
    reals.push_back({"platform.v" + std::to_string(i), [&, i](In& in, double&, double x) { platform(in).v[i] = x; }});
  }
  reals.push_back({"target.horizon", [&](In& in, double&, double x) { target(in).prediction_horizon_s = x; }});
  reals.push_back({"altitude", [](In& in, double&, double x) { in.altitude->height_m = x; }});
  reals.push_back({"battery.volts", [](In& in, double&, double x) { in.battery = hal::BatterySample{in.now_ns, x, 0.5}; }});
  reals.push_back({"battery.fraction", [](In& in, double&, double x) { in.battery = hal::BatterySample{in.now_ns, 12, x}; }});
  reals.push_back({"link_down_s", [](In& in, double&, double x) { in.link_down_s = x; }});
  reals.push_back({"dt", [](In&, double& dt, double x) { dt = x; }});
  std::vector<std::pair<std::string, std::function<void(In&, int64_t)>>> stamps = {
      {"now", [](In& in, int64_t t) { in.now_ns = t; }},
      {"imu.time", [](In& in, int64_t t) { in.imu->time_ns = t; }},
      {"pose.time", [](In& in, int64_t t) { in.pose->time_ns = t; }},
      {"altitude.time", [](In& in, int64_t t) { in.altitude->time_ns = t; }},
      {"target.capture", [&](In& in, int64_t t) { target(in).capture_time_ns = t; }},
      {"target.received", [](In& in, int64_t t) { in.target_received_ns = t; }},
      {"platform.time", [&](In& in, int64_t t) { platform(in).time_ns = t; }},
  };
  const double inf = std::numeric_limits<double>::infinity();
  const double bad_reals[] = {std::numeric_limits<double>::quiet_NaN(), inf, -inf, 1e300, -1e300};
  const int64_t bad_stamps[] = {std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max(), 0};
  const double max_n = base.control.mixer.max_motor_n;
  const double weight = base.control.position.mass_kg * base.control.position.gravity;
  int cases = 0;
  auto fly_corrupted = [&](const std::string& what, const std::function<void(In&, double&)>& corrupt) {
    Flight f = base;
    f.corrupt = corrupt;
    for (int k = 0; k < 40; ++k) {
      f.cycle();
      const auto& o = f.last;
      ASSERT_TRUE(o.motors_on) << what << ", cycle " << k << ", " << mission::name(o.state);
      double sum = 0;
      for (double n : o.motor_n) {
        ASSERT_TRUE(std::isfinite(n) && n >= 0 && n <= max_n) << what << ": motor " << n;
        sum += n;
      }
      ASSERT_GT(sum, 0.5 * weight) << what << ", cycle " << k << ": no thrust in the air";
      ASSERT_TRUE(o.p_d.allFinite() && std::isfinite(o.psi_d)) << what;
    }
    ++cases;
  };
  for (const auto& [name, set] : reals) {
    for (const double x : bad_reals) {
      fly_corrupted(name + "=" + std::to_string(x), [&set, x](In& in, double& dt) { set(in, dt, x); });
    }
  }
  for (const auto& [name, set] : stamps) {
    for (const int64_t t : bad_stamps) {
      fly_corrupted(name + "=" + std::to_string(t), [&set, t](In& in, double&) { set(in, t); });
    }
  }
  EXPECT_EQ(cases, static_cast<int>(reals.size() * std::size(bad_reals) + stamps.size() * std::size(bad_stamps)));
}

TEST(FlightCore, OneBadPoseIsIgnoredAndTheFlightGoesOn) {
  Flight f;
  f.cycle(true);
  for (int k = 0; k < 12000 && f.core.state() != State::kDescend; ++k) f.cycle();
  ASSERT_EQ(f.core.state(), State::kDescend);
  f.corrupt = [](FlightInputs& in, double&) { in.pose->v_world_body.x() = std::numeric_limits<double>::quiet_NaN(); };
  f.cycle();
  EXPECT_EQ(f.last.fault, "unusable mocap pose ignored: flying on the last good one");
  EXPECT_EQ(f.core.state(), State::kDescend);
  f.corrupt = nullptr;
  f.run_for(30);
  EXPECT_EQ(f.core.state(), State::kLanded);
  EXPECT_LT((f.plant.p.head<2>() - f.target.head<2>()).norm(), 0.05);
}

// The second wall: a command that comes out non-finite all the same (here from a broken
// attitude gain) is flown as the level descent, and the mission goes to MocapLost.
TEST(FlightCore, ANonFiniteCommandIsFlownAsTheLevelDescent) {
  control::ControlConfig broken;
  broken.attitude.k_eta.x() = std::numeric_limits<double>::quiet_NaN();
  FlightCore core(broken, mission::Params{}, FlightParams{});
  FlightInputs in;
  in.now_ns = 1'000'000'000;
  in.imu = hal::ImuSample{in.now_ns, Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0, -9.81)};
  in.pose = hal::PoseSample{in.now_ns, Eigen::Vector3d(0, 0, -1.0), Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX())),
                            Eigen::Vector3d::Zero(), true};
  in.start = true;
  FlightOutputs out;
  for (int k = 0; k < 3 && out.fault.empty(); ++k) {
    out = core.step(in, 0.005);
    in.start = false;
  }
  ASSERT_EQ(out.state, State::kTakingOff);
  EXPECT_EQ(out.fault, "non-finite command replaced by the level descent");
  ASSERT_TRUE(out.motors_on);
  for (double n : out.motor_n) EXPECT_TRUE(std::isfinite(n) && n > 0) << n;
  out = core.step(in, 0.005);
  ASSERT_TRUE(out.transition);
  EXPECT_EQ(out.state, State::kMocapLost);
  EXPECT_EQ(out.transition->reason, "non-finite flight command: descending level");
}

// Landing on contact: from the touchdown height the drone goes on down onto the plate at the
// descent's rate and stops its motors once the plate holds it up, instead of stopping them
// 15 cm over the plate and dropping (1.5 m/s). Also in the ground effect over the plate, whose
// cushion holds the drone a few centimetres over it at the thrust and accelerometer of a drone
// at rest: there a rule that stops the motors on those and a still mocap height, without first
// pressing down, dropped it from the cushion at 1.1 m/s (checked).
TEST(FlightCore, LandingOnContactTouchesDownAtTheDescentsRate) {
  for (const auto& [on_contact, cushion] : {std::pair{false, false}, {true, false}, {true, true}}) {
    Flight f;
    f.mission.land_on_contact = on_contact;
    if (cushion) f.rotor_radius_m = 0.1;
    f.core = FlightCore(f.control, f.mission, f.flight);
    f.cycle(true);
    double stopped_in_contact_for = -1, in_contact_s = 0;
    for (int k = 0; k < 12000 && f.core.state() != State::kLanded; ++k) {
      f.cycle();
      in_contact_s = f.plant.contact ? in_contact_s + 0.005 : 0;
      if (f.core.state() == State::kLanded)
        stopped_in_contact_for = f.plant.contact ? in_contact_s : -1;
    }
    ASSERT_EQ(f.core.state(), State::kLanded) << (on_contact ? "on contact" : "at the height");
    EXPECT_EQ(f.log.back().second,
              on_contact ? "contact with the plate: motors stopped" : "touchdown: motors stopped");
    f.run_for(1);
    EXPECT_TRUE(f.plant.contact);
    EXPECT_NEAR(f.plant.p.z(), f.target.z(), 1e-9);
    const double err = (f.plant.p.head<2>() - f.target.head<2>()).norm();
    std::printf(
        "%s%s: touchdown at %.2f m/s, %.1f cm off; motors stopped %.2f s into the contact\n",
        on_contact ? "on contact" : "at the height", cushion ? ", in ground effect" : "",
        f.touchdown_speed, 100 * err, stopped_in_contact_for);
    EXPECT_LT(err, 0.05);
    if (on_contact) {
      EXPECT_LT(f.touchdown_speed, cushion ? 0.5 : 0.3);
      EXPECT_GT(stopped_in_contact_for, 0.1) << "stopped before the plate held it";
      EXPECT_LT(stopped_in_contact_for, 0.5);
    } else {
      EXPECT_GT(f.touchdown_speed, 1.2);
    }
  }
}

// What is not contact, landing on contact: a plate 40 cm lower than the station's estimate
// (the descent stops 30 cm under the estimate, 10 cm over the plate, and holds at hover
// thrust), and a drone held up in Touchdown, 12 cm over the plate, by a push its accelerometer
// does not feel (at 0.75 of hover thrust, not moving: the accelerometer reads 2.5 m/s^2 under
// g, which a drone resting on a plate does not). Either way the motors stop at the timeout and
// not before; without the accelerometer's part of the rule the second presses down at once
// (checked).
TEST(FlightCore, LandingOnContactFeelsNoContactInTheAir) {
  for (const bool pushed : {false, true}) {
    Flight f;
    f.mission.land_on_contact = true;
    f.core = FlightCore(f.control, f.mission, f.flight);
    if (!pushed) {  // the floor and the take-off point lowered to make room under the plate
      f.plant.floor_z = 1.0;
      f.plant.p.z() = 1.0;
      f.plant.platform_z = f.target.z() + 0.4;
    }
    f.cycle(true);
    double touchdown_s = -1, t = 0;
    for (int k = 0; k < 12000 && f.core.state() != State::kLanded; ++k, t += 0.005) {
      f.cycle();
      if (touchdown_s < 0 && f.core.state() == State::kTouchdown) {
        touchdown_s = t;
        if (pushed) f.plant.push = Eigen::Vector3d(0, 0, -2.5);
      }
    }
    ASSERT_EQ(f.core.state(), State::kLanded) << (pushed ? "pushed" : "plate lower");
    EXPECT_EQ(f.log.back().second, "no contact felt in time: motors stopped")
        << (pushed ? "pushed" : "plate lower");
    EXPECT_NEAR(t - touchdown_s, f.mission.contact_timeout_s, 0.02);
  }
}

// Mocap gone at the hover height: the level descent follows its vertical speed on the
// accelerometer and the sonar, and touches down slowly, not at the 1.7 m/s of a fixed
// fraction of hover thrust.
TEST(FlightCore, AfterMocapLossTheDescentTouchesDownSlowly) {
  for (const bool sonar : {true, false}) {
    Flight f;
    f.real_sonar = true;
    f.sonar_dead_below_m = sonar ? 0 : 1e9;
    f.cycle(true);
    for (int k = 0; k < 4000 && f.core.state() != State::kHover; ++k) f.cycle();
    ASSERT_EQ(f.core.state(), State::kHover);
    f.run_for(2);
    ASSERT_NEAR(f.plant.p.z(), -1.5, 0.1);
    f.mocap = false;
    f.run_for(20);
    EXPECT_EQ(f.core.state(), State::kLanded) << (sonar ? "with" : "without") << " the sonar";
    EXPECT_FALSE(f.last.motors_on);
    EXPECT_TRUE(f.plant.contact);
    std::printf("%s the sonar: touchdown at %.2f m/s\n", sonar ? "with" : "without", f.touchdown_speed);
    EXPECT_GT(f.touchdown_speed, 0.2);
    EXPECT_LT(f.touchdown_speed, 0.6);
  }
}

// The sonar stops answering at 0.4 m during a landing in place over the plate, where mocap's
// height never reaches the ground threshold: the land detector sees the rest and stops the
// motors, where before the last echo (0.4 m) kept them running for ever.
TEST(FlightCore, ALandingInPlaceEndsWhenTheSonarDiesNearTheGround) {
  Flight f;
  f.real_sonar = true;
  f.cycle(true);
  for (int k = 0; k < 12000 && !(f.core.state() == State::kDescend && f.target.z() - f.plant.p.z() < 0.8); ++k) f.cycle();
  ASSERT_EQ(f.core.state(), State::kDescend);
  f.cycle(false, false, true);
  ASSERT_EQ(f.core.state(), State::kAbort);
  f.sonar_dead_below_m = 0.4;
  double t = 0;
  while (t < 20 && f.core.state() != State::kLanded) {
    f.cycle();
    t += 0.005;
  }
  EXPECT_EQ(f.core.state(), State::kLanded);
  EXPECT_LT(t, 10.0);
  EXPECT_EQ(f.log.back().second, "landed in place");
  EXPECT_FALSE(f.last.motors_on);
  EXPECT_NEAR(f.plant.p.z(), f.target.z(), 1e-9);  // on the plate
}

}  // namespace
}  // namespace alight::drone_app
