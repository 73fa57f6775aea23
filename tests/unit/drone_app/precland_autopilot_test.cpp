// The simulator's stand-in PX4 vehicle: its precision-landing states flown on the rigid-body
// plant, with LANDING_TARGETs as a station would send them, and its MAVLink side against
// hand-made frames.
#include "drone_app/platform/sim/precland_autopilot.hpp"

#include <gtest/gtest.h>

#include "drone_app/platform/sim/autopilot_link.hpp"
#include "protocol/mavlink/messages.hpp"
#include "rigid_body_plant.hpp"

namespace alight::drone_app::sim_platform {
namespace {

using S = PreclandState;

struct Vehicle {
  control::ControlConfig control;
  PreclandParams params;
  testing::Plant plant;
  std::optional<PreclandAutopilot> autopilot;
  Eigen::Vector3d target{0.6, -0.3, -0.2};
  Eigen::Vector2d target_v = Eigen::Vector2d::Zero();
  double lead_s = 0;    // the station's lead: the target sent this far ahead on its motion
  bool visible = true;  // false: nothing is sent
  bool have_estimate = true;
  std::optional<Eigen::Vector2d> land_xy;
  bool waypoint_on_platform = false;  // the land waypoint kept on the platform, as on its mocap
  double t = 0;
  int cycles = 0;
  std::vector<std::pair<S, std::string>> log;
  PreclandOutputs last;
  std::optional<Eigen::Vector2d> touched_at;

  Vehicle() {
    plant.floor_z = 0;
    plant.platform_xy = target.head<2>();
    plant.platform_z = target.z();
  }
  void start() { autopilot.emplace(control, params); }

  // One 5 ms cycle; a LANDING_TARGET every third (a 66 Hz camera's answers) where the camera
  // sees the plate.
  void cycle(bool start_cmd = false) {
    target.head<2>() += 0.005 * target_v;
    plant.platform_xy = target.head<2>();
    PreclandInputs in;
    in.t_s = t;
    if (have_estimate) {
      in.p = plant.p;
      in.v = plant.v;
    }
    in.q = plant.q;
    in.omega = plant.w;
    in.start = start_cmd;
    in.land_xy = waypoint_on_platform ? std::optional<Eigen::Vector2d>(target.head<2>()) : land_xy;
    const double h = target.z() - plant.p.z();
    if (visible && ++cycles % 3 == 0 && h > 0.05 &&
        (plant.p.head<2>() - target.head<2>()).norm() < 0.6 * h + 0.2) {
      Eigen::Vector3d sent = target;
      sent.head<2>() += lead_s * target_v;
      in.target = sent;
    }
    last = autopilot->step(in);
    if (last.transition) log.emplace_back(last.state, std::string(*last.transition));
    for (int k = 0; k < 5; ++k) {
      const bool in_air = !plant.contact;
      if (last.motors_on) {
        plant.step_motors(last.motor_n, control.mixer.arm_m, control.mixer.yaw_per_thrust_m, 0.001);
      } else {
        plant.step(0, Eigen::Vector3d::Zero(), 0.001);
      }
      if (in_air && plant.contact && !touched_at) touched_at = plant.p.head<2>();
    }
    t += 0.005;
  }
  void run_for(double s) {
    for (int k = 0; k < static_cast<int>(s / 0.005); ++k) cycle();
  }
  std::vector<S> states() const {
    std::vector<S> s;
    for (const auto& [st, why] : log) s.push_back(st);
    return s;
  }
};

TEST(PreclandAutopilot, ClimbsFliesAboveTheTargetDescendsAndLandsOnIt) {
  Vehicle v;
  v.start();
  v.cycle(true);
  v.run_for(30);
  ASSERT_FALSE(v.log.empty());
  EXPECT_EQ(v.states().front(), S::kTakeoff);
  EXPECT_EQ(v.states().back(), S::kLanded);
  const auto s = v.states();
  for (S want : {S::kStart, S::kHorizontalApproach, S::kDescendAboveTarget}) {
    EXPECT_NE(std::find(s.begin(), s.end(), want), s.end()) << name(want);
  }
  EXPECT_EQ(std::find(s.begin(), s.end(), S::kFallback), s.end());
  ASSERT_TRUE(v.touched_at);
  EXPECT_LT((*v.touched_at - v.target.head<2>()).norm(), 0.05);
  EXPECT_NEAR(v.plant.p.z(), v.target.z(), 1e-9);  // on the plate
  EXPECT_FALSE(v.last.motors_on);
}

TEST(PreclandAutopilot, NoTargetAtTheWaypointIsALandingWhereItIs) {
  Vehicle v;
  v.visible = false;
  v.land_xy = Eigen::Vector2d(-0.5, 0.4);
  v.start();
  v.cycle(true);
  v.run_for(40);
  const std::vector<S> want = {S::kTakeoff, S::kStart, S::kFallback, S::kLanded};
  EXPECT_EQ(v.states(), want);
  ASSERT_TRUE(v.touched_at);
  EXPECT_LT((*v.touched_at - *v.land_xy).norm(), 0.05);  // it flew to the waypoint first
  EXPECT_NEAR(v.plant.p.z(), 0, 1e-9);                   // on the floor
}

TEST(PreclandAutopilot, ATargetLostInTheApproachSendsItBackToTheWaypoint) {
  Vehicle v;
  v.land_xy = Eigen::Vector2d(0.3, -0.3);
  v.params.above_target_s = 1e9;  // stays in the approach
  v.start();
  v.cycle(true);
  while (v.autopilot->state() != S::kHorizontalApproach && v.t < 20) v.cycle();
  ASSERT_EQ(v.autopilot->state(), S::kHorizontalApproach);
  v.visible = false;
  // PLD_BTOUT: the target it has is used this long, then it is lost.
  v.run_for(v.params.btout_s - 0.1);
  EXPECT_EQ(v.autopilot->state(), S::kHorizontalApproach);
  v.run_for(0.2);
  EXPECT_EQ(v.autopilot->state(), S::kStart);
  EXPECT_EQ(v.log.back().second, "target lost in the approach: back to the land waypoint");
  EXPECT_NEAR(v.last.p_sp.x(), 0.3, 1e-12);
  EXPECT_NEAR(v.last.p_sp.y(), -0.3, 1e-12);
  v.visible = true;
  v.run_for(5);
  EXPECT_EQ(v.autopilot->state(), S::kHorizontalApproach);
}

// A vehicle that flies to where the target is lags a moving one by its speed over the
// position loop's gain; sent that much ahead, it does not.
TEST(PreclandAutopilot, AMovingTargetIsTrailedByItsSpeedOverTheGainUnlessLed) {
  for (const double lead : {0.0, 1.0 / PreclandParams{}.xy_p}) {
    Vehicle v;
    v.target_v = Eigen::Vector2d(0.2, 0);
    v.lead_s = lead;
    v.waypoint_on_platform = true;
    v.params.above_target_s = 1e9;  // stays in the approach, to measure it
    v.start();
    v.cycle(true);
    v.run_for(25);
    ASSERT_EQ(v.autopilot->state(), S::kHorizontalApproach) << lead;
    const double behind = v.target.x() - v.plant.p.x();
    if (lead == 0) {
      EXPECT_NEAR(behind, 0.2 / v.params.xy_p, 0.03);
    } else {
      EXPECT_NEAR(behind, 0, 0.03);
    }
    EXPECT_NEAR(v.target.y() - v.plant.p.y(), 0, 0.03);
  }
}

TEST(PreclandAutopilot, WithoutAnEstimateNothingFlies) {
  Vehicle v;
  v.have_estimate = false;
  v.start();
  v.cycle(true);
  v.run_for(1);
  EXPECT_FALSE(v.last.motors_on);
  EXPECT_EQ(v.autopilot->state(), S::kIdle);
  EXPECT_NEAR(v.plant.p.z(), 0, 1e-9);
}

TEST(PreclandAutopilot, ItsStatesShowAsTheMissionsInTheReport) {
  EXPECT_EQ(report_state(S::kTakeoff), mission::State::kTakingOff);
  EXPECT_EQ(report_state(S::kDescendAboveTarget), mission::State::kDescend);
  EXPECT_EQ(report_state(S::kFallback), mission::State::kLandInPlace);
  EXPECT_EQ(report_state(S::kLanded), mission::State::kLanded);
  EXPECT_EQ(name(S::kHorizontalApproach), "HorizontalApproach");
}

namespace mav = protocol::mavlink;

std::vector<uint8_t> frame_of(const mav::Message& m, uint8_t seq = 0) {
  std::vector<uint8_t> out;
  mav::append_message(m, seq, 1, 191, out);
  return out;
}

TEST(AutopilotMavlink, TakesOnlyLocalNedPositionsAsPx4Does) {
  AutopilotMavlink ap;
  mav::LandingTarget lt;
  lt.frame = 1;  // MAV_FRAME_LOCAL_NED
  lt.position_valid = 1;
  lt.x = 1.5f;
  lt.y = -0.25f;
  lt.z = -0.2f;
  EXPECT_TRUE(ap.receive(frame_of(lt, 0), 0).empty());
  auto body = lt;
  body.frame = 12;  // MAV_FRAME_BODY_FRD: ArduPilot's
  ap.receive(frame_of(body, 1), 0);
  auto no_position = lt;
  no_position.position_valid = 0;
  ap.receive(frame_of(no_position, 2), 0);
  EXPECT_EQ(ap.taken(), 1u);
  EXPECT_EQ(ap.refused(), 2u);
  // Each in its place, so that each pairs with its answer.
  ASSERT_EQ(ap.targets().size(), 3u);
  ASSERT_TRUE(ap.targets()[0]);
  EXPECT_FLOAT_EQ(ap.targets()[0]->x(), 1.5f);
  EXPECT_FLOAT_EQ(ap.targets()[0]->y(), -0.25f);
  EXPECT_FLOAT_EQ(ap.targets()[0]->z(), -0.2f);
  EXPECT_FALSE(ap.targets()[1]);
  EXPECT_FALSE(ap.targets()[2]);
}

TEST(AutopilotMavlink, AnswersTimesyncRequestsAndSurvivesGarbage) {
  AutopilotMavlink ap(1, 1);
  mav::Timesync request;
  request.ts1 = 123456789;
  request.target_system = 1;
  request.target_component = 1;
  std::vector<uint8_t> bytes = {0xfd, 0x09, 0x00, 0x00, 0x42, 0x13, 0x37};  // a frame cut short
  bytes.resize(bytes.size() + 40, 0x5a);
  const auto tail = frame_of(request);
  bytes.insert(bytes.end(), tail.begin(), tail.end());
  const auto reply = ap.receive(bytes, 987654321);
  ASSERT_FALSE(reply.empty());
  mav::Parser parser(mav::definition);
  int answers = 0;
  parser.feed(reply, [&](const mav::Frame& f) {
    const auto m = mav::message_of(f);
    ASSERT_TRUE(m);
    const auto* ts = std::get_if<mav::Timesync>(&*m);
    ASSERT_TRUE(ts);
    EXPECT_EQ(ts->tc1, 987654321);
    EXPECT_EQ(ts->ts1, 123456789);
    EXPECT_EQ(f.system_id, 1);
    EXPECT_EQ(f.component_id, 1);
    ++answers;
  });
  EXPECT_EQ(answers, 1);
  EXPECT_GT(ap.parser_stats().garbage_bytes + ap.parser_stats().bad_crc, 0u);
  EXPECT_TRUE(ap.targets().empty());
  // Its heartbeat says what it is: a PX4 quadrotor.
  int heartbeats = 0;
  parser.feed(ap.heartbeat(), [&](const mav::Frame& f) {
    const auto m = mav::message_of(f);
    ASSERT_TRUE(m);
    const auto* hb = std::get_if<mav::Heartbeat>(&*m);
    ASSERT_TRUE(hb);
    EXPECT_EQ(hb->type, 2);
    EXPECT_EQ(hb->autopilot, 12);
    ++heartbeats;
  });
  EXPECT_EQ(heartbeats, 1);
}

}  // namespace
}  // namespace alight::drone_app::sim_platform
