#include <gtest/gtest.h>

#include "drone_app/mission/mission.hpp"

namespace alight::drone_app::mission {
namespace {

const Params kParams;

// Nominal flying inputs: everything healthy, nothing requested.
Inputs healthy() {
  Inputs i;
  i.ready_to_arm = true;
  i.on_ground = false;
  i.target_fresh = true;
  i.altitude_m = 1.5;
  i.height_over_target_m = 1.3;
  return i;
}

void expect(State from, const Inputs& in, std::optional<State> to, const char* reason_part = "") {
  const auto t = next(from, in, kParams);
  if (!to) {
    EXPECT_FALSE(t) << name(from) << " -> " << (t ? name(t->to) : "") << " (" << (t ? t->reason : "") << ")";
    return;
  }
  ASSERT_TRUE(t) << name(from) << " should go to " << name(*to);
  EXPECT_EQ(t->to, *to) << name(from) << ": " << t->reason;
  EXPECT_NE(t->reason.find(reason_part), std::string_view::npos) << t->reason;
}

TEST(Mission, EveryRowOfTheTable) {
  Inputs i = healthy();
  // Kill from every state that may spin; none from Idle, Landed or Kill itself.
  for (int k = 0; k < kStateCount; ++k) {
    const State s = static_cast<State>(k);
    Inputs in = healthy();
    in.kill = true;
    const bool spins = s != State::kIdle && s != State::kLanded && s != State::kKill;
    expect(s, in, spins ? std::optional(State::kKill) : std::nullopt, "kill");
    in.kill = false;
    in.motor_fault = true;
    expect(s, in, spins ? std::optional(State::kKill) : std::nullopt, "motor fault");
  }
  i = healthy();
  i.start = true;
  i.on_ground = true;
  i.motor_fault = true;
  expect(State::kIdle, i, std::nullopt);  // no arming with a motor fault
  i = healthy();
  i.mocap_fresh = false;
  expect(State::kDescend, i, State::kMocapLost, "mocap");
  expect(State::kIdle, i, std::nullopt);  // on the ground, mocap loss is no failsafe
  i.on_ground = true;
  expect(State::kMocapLost, i, State::kLanded);
  i = healthy();
  i.battery_low = true;
  expect(State::kHover, i, State::kBatteryLow, "battery");
  expect(State::kDescend, i, std::nullopt);  // a landing under way goes on
  expect(State::kBatteryLow, i, State::kLandInPlace);
  i = healthy();
  i.abort = true;
  expect(State::kAlign, i, State::kAbort, "abort");
  i.abort = false;
  i.time_in_state_s = kParams.abort_hold_s;
  expect(State::kAbort, i, State::kLandInPlace, "abort");
  i = healthy();
  i.link_up = false;
  expect(State::kDescend, i, State::kLinkLost, "link");
  i.link_down_s = kParams.link_lost_land_after_s;
  expect(State::kLinkLost, i, State::kLandInPlace, "link");
  i.link_up = true;
  expect(State::kLinkLost, i, State::kHover, "link back");
  i = healthy();
  i.on_ground = true;
  expect(State::kLandInPlace, i, State::kLanded);
  i = healthy();
  i.land = true;
  expect(State::kHover, i, State::kAlign, "operator land");
  i = Inputs{};
  i.start = true;
  expect(State::kIdle, i, std::nullopt);  // not ready to arm
  i.ready_to_arm = true;
  expect(State::kIdle, i, State::kArmed);
  expect(State::kArmed, i, State::kTakingOff);
  i = healthy();
  i.altitude_m = kParams.hover_altitude_m - 0.5;
  expect(State::kTakingOff, i, std::nullopt);
  i.altitude_m = kParams.hover_altitude_m;
  expect(State::kTakingOff, i, State::kHover);
  i = healthy();
  i.moving_platform = true;
  expect(State::kHover, i, State::kTrackOnMocap, "moving");
  i.moving_platform = false;
  expect(State::kHover, i, State::kAlign, "target in view");
  i = healthy();
  i.time_in_state_s = kParams.track_min_s;
  expect(State::kTrackOnMocap, i, std::nullopt);  // filter not converged
  i.filter_converged = true;
  expect(State::kTrackOnMocap, i, State::kAlign, "converged");
  i = healthy();
  i.target_fresh = false;
  for (State s : {State::kAlign, State::kDescend}) expect(s, i, State::kTargetLost, "target lost");
  expect(State::kTouchdown, i, std::nullopt);  // the last half second flies on the prediction
  i.time_in_state_s = kParams.target_lost_hold_s;
  expect(State::kTargetLost, i, State::kSearch, "search");
  i.search_tries = kParams.search_max_tries;
  expect(State::kTargetLost, i, State::kLandInPlace, "not found");
  i.target_fresh = true;
  expect(State::kTargetLost, i, State::kAlign, "back");
  expect(State::kSearch, i, State::kAlign, "reacquired");
  i.target_fresh = false;
  i.time_in_state_s = kParams.search_climb_s;
  expect(State::kSearch, i, State::kTargetLost, "search climb over");
  i = healthy();
  i.horizontal_error_m = 0.05;
  i.aligned_for_s = 0.5;
  expect(State::kAlign, i, std::nullopt);  // not long enough
  i.aligned_for_s = kParams.align_hold_s;
  expect(State::kAlign, i, State::kDescend, "aligned");
  i.height_over_target_m = 0.5;
  expect(State::kDescend, i, std::nullopt);
  i.height_over_target_m = kParams.touchdown_height_m;
  expect(State::kDescend, i, State::kTouchdown);
  i.time_in_state_s = kParams.touchdown_hold_s;
  expect(State::kTouchdown, i, State::kLanded, "motors stopped");
}

// Landing on contact: Touchdown ends when the plate holds the drone up, not after a fixed
// time at the touchdown height; without a contact, after contact_timeout_s all the same.
TEST(Mission, LandingOnContactEndsTouchdownOnContactOrItsTimeout) {
  Params p;
  p.land_on_contact = true;
  Inputs i = healthy();
  i.height_over_target_m = 0.05;
  i.time_in_state_s = p.touchdown_hold_s;
  EXPECT_FALSE(next(State::kTouchdown, i, p)) << "the fixed time at the height is not the end";
  i.contact = true;
  auto t = next(State::kTouchdown, i, p);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, State::kLanded);
  EXPECT_EQ(t->reason, "contact with the plate: motors stopped");
  i.contact = false;
  i.time_in_state_s = p.contact_timeout_s;
  t = next(State::kTouchdown, i, p);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, State::kLanded);
  EXPECT_EQ(t->reason, "no contact felt in time: motors stopped");
  i.time_in_state_s = 0.1;
  i.contact = true;
  p.land_on_contact = false;
  EXPECT_FALSE(next(State::kTouchdown, i, p))
      << "a contact means nothing to the fixed-height landing";
}

TEST(Mission, UrgentTriggersWin) {
  Inputs i = healthy();
  i.kill = true;
  i.mocap_fresh = false;
  i.battery_low = true;
  i.abort = true;
  expect(State::kDescend, i, State::kKill);
  i.kill = false;
  expect(State::kDescend, i, State::kMocapLost);
  i.mocap_fresh = true;
  expect(State::kHover, i, State::kBatteryLow);
}

// Runs a scripted sequence: each step sets inputs, and the mission takes every transition it
// can that cycle (the runner calls next() once a cycle; time_in_state resets on a change).
struct Script {
  State s = State::kIdle;
  double t_in = 0;
  std::vector<State> visited{State::kIdle};
  void cycle(Inputs in, double dt = 0.1) {
    in.time_in_state_s = t_in;
    if (const auto t = next(s, in, kParams)) {
      s = t->to;
      t_in = 0;
      visited.push_back(s);
    } else {
      t_in += dt;
    }
  }
};

TEST(Mission, AFullLandingOnAMovingPlatform) {
  Script m;
  Inputs i;
  i.start = i.ready_to_arm = true;
  m.cycle(i);
  m.cycle(i);
  i = healthy();
  i.moving_platform = true;
  i.altitude_m = 1.5;
  m.cycle(i);  // at altitude
  for (int k = 0; k < 40; ++k) m.cycle(i);  // tracking; converges at last
  i.filter_converged = true;
  for (int k = 0; k < 5; ++k) m.cycle(i);
  i.horizontal_error_m = 0.03;
  for (int k = 0; k < 15; ++k) {
    i.aligned_for_s = 0.1 * k;
    m.cycle(i);
  }
  i.height_over_target_m = 0.1;
  for (int k = 0; k < 10; ++k) m.cycle(i);
  const std::vector<State> want = {State::kIdle,  State::kArmed,   State::kTakingOff, State::kHover,
                                   State::kTrackOnMocap, State::kAlign, State::kDescend, State::kTouchdown, State::kLanded};
  EXPECT_EQ(m.visited, want);
  EXPECT_FALSE(motors_allowed(m.s));
}

TEST(Mission, LinkLostHoldsThenLandsInPlaceOrResumes) {
  Script m;
  m.s = State::kDescend;
  Inputs i = healthy();
  i.link_up = false;
  m.cycle(i);
  EXPECT_EQ(m.s, State::kLinkLost);
  i.link_up = true;
  m.cycle(i);
  EXPECT_EQ(m.s, State::kHover);  // the station came back: resume
  i.link_up = false;
  m.cycle(i);
  for (int k = 0; k < 60; ++k) {
    i.link_down_s = 0.1 * k;
    m.cycle(i);
  }
  EXPECT_EQ(m.s, State::kLandInPlace);
  i.on_ground = true;
  m.cycle(i);
  EXPECT_EQ(m.s, State::kLanded);
}

// An abort, once given, holds: a link lost during its hold and back again must not resume the
// landing on the target through Hover.
TEST(Mission, AnAbortOutlivesAShortLinkLoss) {
  Script m;
  m.s = State::kAlign;
  Inputs i = healthy();
  i.abort = true;
  m.cycle(i);
  ASSERT_EQ(m.s, State::kAbort);
  i.abort = false;
  i.link_up = false;
  i.link_down_s = 0.3;
  m.cycle(i);
  EXPECT_EQ(m.s, State::kAbort);
  i.link_up = true;
  i.link_down_s = 0;
  m.cycle(i);
  EXPECT_EQ(m.s, State::kAbort);
  for (int k = 0; k < 25; ++k) m.cycle(i);
  EXPECT_EQ(m.s, State::kLandInPlace);
  i.link_up = false;
  m.cycle(i);
  i.link_up = true;
  m.cycle(i);
  EXPECT_EQ(m.s, State::kLandInPlace);
  const std::vector<State> want = {State::kIdle, State::kAbort, State::kLandInPlace};
  EXPECT_EQ(m.visited, want);
}

TEST(Mission, ALandingThatNeverSeesTheGroundTimesOut) {
  Inputs i = healthy();
  i.landing_overdue = true;
  expect(State::kLandInPlace, i, State::kLanded, "timed out");
  i.mocap_fresh = false;
  expect(State::kMocapLost, i, State::kLanded, "timed out");
  i = healthy();
  i.numeric_fault = true;
  expect(State::kDescend, i, State::kMocapLost, "non-finite");
  expect(State::kIdle, i, std::nullopt);
}

TEST(Mission, TargetLostSearchesTwiceThenLandsInPlace) {
  Script m;
  m.s = State::kDescend;
  Inputs i = healthy();
  i.target_fresh = false;
  int climbs = 0;
  for (int k = 0; k < 200 && m.s != State::kLandInPlace; ++k) {
    i.search_tries = climbs;
    const State before = m.s;
    m.cycle(i);
    if (before != State::kSearch && m.s == State::kSearch) ++climbs;
  }
  EXPECT_EQ(climbs, kParams.search_max_tries);
  EXPECT_EQ(m.s, State::kLandInPlace);
}

TEST(Mission, OccludedTargetReacquiredDuringTheClimb) {
  Script m;
  m.s = State::kDescend;
  Inputs i = healthy();
  i.target_fresh = false;
  for (int k = 0; k < 15; ++k) m.cycle(i);
  EXPECT_EQ(m.s, State::kSearch);
  i.target_fresh = true;
  m.cycle(i);
  EXPECT_EQ(m.s, State::kAlign);
}

TEST(Mission, MotorsGate) {
  for (int k = 0; k < kStateCount; ++k) {
    const State s = static_cast<State>(k);
    EXPECT_EQ(motors_allowed(s), s != State::kIdle && s != State::kLanded && s != State::kKill) << name(s);
    EXPECT_FALSE(name(s).empty());
  }
}

}  // namespace
}  // namespace alight::drone_app::mission

namespace alight::drone_app::mission {
namespace {

// The calibration flight: from Hover once the marker is in view, the pattern, then the landing
// as always; the failsafes and the operator's land apply during it as in any flight.
TEST(Mission, TheCalibrationFlightFliesThePatternBeforeTheLanding) {
  Params p;
  p.calibration_flight = true;
  auto go = [&](State from, const Inputs& in) { return next(from, in, p); };
  Inputs i = healthy();
  i.time_in_state_s = 0;
  ASSERT_TRUE(go(State::kHover, i));
  EXPECT_EQ(go(State::kHover, i)->to, State::kCalibrate);
  i.target_fresh = false;
  EXPECT_FALSE(go(State::kHover, i));      // not before the marker is in view
  EXPECT_FALSE(go(State::kCalibrate, i));  // and its loss is no failsafe here: it flies on mocap
  i = healthy();
  i.moving_platform = true;
  EXPECT_EQ(go(State::kHover, i)->to,
            State::kTrackOnMocap);  // a moving platform is not calibrated on
  i = healthy();
  i.time_in_state_s = p.calibration.duration_s() - 0.01;
  EXPECT_FALSE(go(State::kCalibrate, i));
  i.time_in_state_s = p.calibration.duration_s();
  EXPECT_EQ(go(State::kCalibrate, i)->to, State::kAlign);
  i = healthy();
  i.land = true;
  EXPECT_EQ(go(State::kCalibrate, i)->to, State::kAlign);
  i = healthy();
  i.mocap_fresh = false;
  EXPECT_EQ(go(State::kCalibrate, i)->to, State::kMocapLost);
  i = healthy();
  i.link_up = false;
  EXPECT_EQ(go(State::kCalibrate, i)->to, State::kLinkLost);
  EXPECT_EQ(name(State::kCalibrate), "Calibrate");
  EXPECT_TRUE(motors_allowed(State::kCalibrate));
  // Without the calibration flight, Hover goes to Align as it always did.
  EXPECT_EQ(next(State::kHover, healthy(), kParams)->to, State::kAlign);
}

TEST(CalibrationPattern, ThreeHeightsASweepAndSidewaysMovesWithTheirRates) {
  const CalibrationPattern p;
  EXPECT_DOUBLE_EQ(pattern_at(p, 1).height_m, 0.6);
  EXPECT_DOUBLE_EQ(pattern_at(p, 17).height_m, 1.0);
  EXPECT_DOUBLE_EQ(pattern_at(p, 47).height_m, 1.4);
  double max_yaw = 0, max_x = 0;
  for (double t = 0; t < p.duration_s(); t += 0.05) {
    const auto a = pattern_at(p, t), b = pattern_at(p, t + 1e-6);
    EXPECT_NEAR(((b.offset - a.offset) / 1e-6 - a.velocity).norm(), 0, 1e-4) << t;
    max_yaw = std::max(max_yaw, std::abs(a.yaw_offset_rad));
    max_x = std::max(max_x, std::abs(a.offset.x()));
  }
  EXPECT_NEAR(max_yaw, p.yaw_rad, 0.01);
  EXPECT_NEAR(max_x, p.side_m, 0.001);
}

}  // namespace
}  // namespace alight::drone_app::mission
