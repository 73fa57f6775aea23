// Target states as LANDING_TARGETs in each autopilot's form, and the link that carries
// them: what it sends, what it answers, what it ignores.
#include <gtest/gtest.h>

#include <cmath>

#include "common/config.hpp"
#include "protocol/mavlink/landing_target_link.hpp"
#include "protocol/mavlink/mavlink_params.hpp"

namespace alight::protocol::mavlink {
namespace {

namespace mav = protocol::mavlink;

protocol::TargetState answer_with(const Eigen::Vector3d& predicted, const Eigen::Vector3d& filtered,
                                  const Eigen::Vector3d& measured) {
  protocol::TargetState a;
  a.detected = true;
  a.filter_valid = true;
  a.marker_id = 7;
  a.predicted.head<3>() = predicted;
  a.predicted(3) = 0.3;
  a.filtered.head<3>() = filtered;
  a.filtered(3) = 0.2;
  a.measured.head<3>() = measured;
  a.measured(3) = 0.1;
  return a;
}

const Eigen::Vector3d kNoCamera = Eigen::Vector3d::Zero();
const Eigen::Vector3d kNowhere = Eigen::Vector3d::Zero();  // a state the test does not read

TEST(LandingTarget, Px4TakesThePositionInItsLocalNedFrameFromTheChosenState) {
  const auto a = answer_with({1.0, 2.0, -0.2}, {0.9, 1.9, -0.2}, {0.8, 1.8, -0.21});
  LandingTargetConfig c;
  const auto m = landing_target(a, std::nullopt, kNoCamera, 123456, c);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->frame, 1);  // MAV_FRAME_LOCAL_NED: PX4 takes no other
  EXPECT_EQ(m->position_valid, 1);
  EXPECT_EQ(m->time_usec, 123456u);
  EXPECT_EQ(m->target_num, 0);  // one target: the marker ids (up to 999) do not fit its byte
  EXPECT_EQ(m->type, 2);        // LANDING_TARGET_TYPE_VISION_FIDUCIAL
  EXPECT_FLOAT_EQ(m->x, 1.0f);
  EXPECT_FLOAT_EQ(m->y, 2.0f);
  EXPECT_FLOAT_EQ(m->z, -0.2f);
  // The platform's heading, 0.3 rad about down.
  EXPECT_NEAR(m->q[0], std::cos(0.15), 1e-6);
  EXPECT_NEAR(m->q[3], std::sin(0.15), 1e-6);
  c.target = TargetSource::kFiltered;
  EXPECT_FLOAT_EQ(landing_target(a, std::nullopt, kNoCamera, 0, c)->x, 0.9f);
  c.target = TargetSource::kMeasured;
  EXPECT_FLOAT_EQ(landing_target(a, std::nullopt, kNoCamera, 0, c)->x, 0.8f);
  EXPECT_FLOAT_EQ(landing_target(a, std::nullopt, kNoCamera, 0, c)->z, -0.21f);
}

TEST(LandingTarget, Px4LocalFrameTurnedFromTheWorldsAxes) {
  const auto a = answer_with({1.0, 0.0, -0.2}, kNowhere, kNowhere);
  LandingTargetConfig c;
  c.world_yaw_deg = 90;  // the world's x points east
  const auto m = landing_target(a, std::nullopt, kNoCamera, 0, c);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->x, 0.0f, 1e-6);
  EXPECT_NEAR(m->y, 1.0f, 1e-6);
  EXPECT_NEAR(m->z, -0.2f, 1e-6);
  // Heading 0.3 rad in the world is 0.3 + pi/2 in the local frame.
  EXPECT_NEAR(2 * std::atan2(m->q[3], m->q[0]), 0.3 + M_PI / 2, 1e-6);
}

TEST(LandingTarget, ALeadMovesThePredictionOnAtTheFiltersVelocityAndTurn) {
  auto a = answer_with({1.0, 2.0, -0.2}, kNowhere, kNowhere);
  a.predicted(3) = 0;
  a.predicted.segment<3>(4) = Eigen::Vector3d(0.2, -0.1, 0);
  LandingTargetConfig c;
  c.lead_s = 1.0;
  auto m = landing_target(a, std::nullopt, kNoCamera, 0, c);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->x, 1.2f, 1e-6);
  EXPECT_NEAR(m->y, 1.9f, 1e-6);
  EXPECT_NEAR(m->z, -0.2f, 1e-6);
  // Turning at 0.5 rad/s heading along x at 0.2 m/s: a second on, it has turned by 0.5 rad on a
  // circle of radius 0.4 m.
  a.predicted.segment<4>(4) = Eigen::Vector4d(0.2, 0, 0, 0.5);
  m = landing_target(a, std::nullopt, kNoCamera, 0, c);
  EXPECT_NEAR(m->x, 1.0 + 0.4 * std::sin(0.5), 1e-5);
  EXPECT_NEAR(m->y, 2.0 + 0.4 * (1 - std::cos(0.5)), 1e-5);
  // The filtered state and the measurement take no lead.
  c.target = TargetSource::kFiltered;
  a.filtered = a.predicted;
  EXPECT_FLOAT_EQ(landing_target(a, std::nullopt, kNoCamera, 0, c)->x, 1.0f);
}

TEST(LandingTarget, NothingIsSentWithoutAMarkerInTheImageOrAFilter) {
  auto a = answer_with({1, 2, 0}, {1, 2, 0}, {1, 2, 0});
  LandingTargetConfig c;
  a.detected = false;  // the filter still predicts, but nothing was seen
  for (const auto s :
       {TargetSource::kPredicted, TargetSource::kFiltered, TargetSource::kMeasured}) {
    c.target = s;
    EXPECT_FALSE(landing_target(a, std::nullopt, kNoCamera, 0, c));
  }
  a.detected = true;
  a.filter_valid = false;
  c.target = TargetSource::kPredicted;
  EXPECT_FALSE(landing_target(a, std::nullopt, kNoCamera, 0, c));
  c.target = TargetSource::kFiltered;
  EXPECT_FALSE(landing_target(a, std::nullopt, kNoCamera, 0, c));
  c.target = TargetSource::kMeasured;
  EXPECT_TRUE(landing_target(a, std::nullopt, kNoCamera, 0, c));
}

// ArduPilot's own reading of the message (AC_PrecLand_MAVLink): the unit vector from the
// angles, and from the position fields over the distance.
Eigen::Vector3d ardupilot_vector_from_angles(const mav::LandingTarget& m) {
  return Eigen::Vector3d(-std::tan(m.angle_y), std::tan(m.angle_x), 1.0).normalized();
}

TEST(LandingTarget, ArduPilotTakesTheVectorFromTheCameraInTheBodyFrameAtCapture) {
  // The drone 2 m above the floor, turned 90 degrees right; the camera 2 cm below its centre;
  // the target 0.5 m north and 0.3 m west of the drone, on the floor.
  DronePose drone;
  drone.p_world_body = {1.0, 1.0, -2.0};
  drone.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d cam(0, 0, 0.02);
  const auto a = answer_with({1.5, 0.7, 0.0}, kNowhere, kNowhere);
  LandingTargetConfig c;
  c.flavour = Flavour::kArduPilot;
  const auto m = landing_target(a, drone, cam, 42, c);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->frame, 12);  // MAV_FRAME_BODY_FRD
  EXPECT_EQ(m->position_valid, 1);
  // Facing east, north is to the left and west is behind: forward -0.3, right -0.5, down 1.98.
  EXPECT_NEAR(m->x, -0.3f, 1e-6);
  EXPECT_NEAR(m->y, -0.5f, 1e-6);
  EXPECT_NEAR(m->z, 1.98f, 1e-6);
  const Eigen::Vector3d r(-0.3, -0.5, 1.98);
  EXPECT_NEAR(m->distance, r.norm(), 1e-6);
  const Eigen::Vector3d from_position = Eigen::Vector3d(m->x, m->y, m->z) / m->distance;
  EXPECT_LT((ardupilot_vector_from_angles(*m) - r.normalized()).norm(), 1e-6);
  EXPECT_LT((from_position - r.normalized()).norm(), 1e-6);
}

TEST(LandingTarget, ArduPilotGetsNothingWithoutThePoseOrForATargetAboveTheCamera) {
  const auto a = answer_with({0, 0, 0}, kNowhere, kNowhere);
  LandingTargetConfig c;
  c.flavour = Flavour::kArduPilot;
  EXPECT_FALSE(landing_target(a, std::nullopt, kNoCamera, 0, c));
  DronePose on_the_floor;
  on_the_floor.p_world_body = {0, 0, 0.5};  // below the target's plane
  EXPECT_FALSE(landing_target(a, on_the_floor, kNoCamera, 0, c));
}

std::vector<mav::Frame> frames_of(const std::vector<uint8_t>& bytes,
                                  std::optional<mav::SigningKey> key = std::nullopt) {
  mav::Parser p(mav::definition, key);
  std::vector<mav::Frame> out;
  p.feed(bytes, [&](const mav::Frame& f) { out.push_back(f); });
  return out;
}

TEST(LandingTargetLink, EachAnswerIsOneFrameOfTheDronesSystemStampedNoLaterThanNow) {
  LinkConfig c;
  c.system_id = 7;
  LandingTargetLink link(c);
  const auto a = answer_with({1, 2, -0.2}, kNowhere, kNowhere);
  const auto bytes =
      link.answer(a, std::nullopt, kNoCamera, 5'000'000'000, Instant{6'000'000'000, 0});
  const auto got = frames_of(bytes);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].system_id, 7);
  EXPECT_EQ(got[0].component_id, 191);
  const auto m = std::get<mav::LandingTarget>(*mav::message_of(got[0]));
  EXPECT_EQ(m.time_usec, 5'000'000u);
  EXPECT_FLOAT_EQ(m.y, 2.0f);
  // A capture stamped ahead of now (a clock offset gone wrong) is sent as now.
  const auto ahead =
      frames_of(link.answer(a, std::nullopt, kNoCamera, 9'000'000'000, Instant{6'000'000'000, 0}));
  EXPECT_EQ(std::get<mav::LandingTarget>(*mav::message_of(ahead.at(0))).time_usec, 6'000'000u);
  EXPECT_EQ(ahead[0].sequence, got[0].sequence + 1);
  auto lost = a;
  lost.detected = false;
  EXPECT_TRUE(link.answer(lost, std::nullopt, kNoCamera, 0, Instant{6'000'000'000, 0}).empty());
  EXPECT_EQ(link.stats().landing_targets, 2u);
  EXPECT_EQ(link.stats().answers_without_target, 1u);
}

TEST(LandingTargetLink, HeartbeatSaysAnOnboardControllerThatFliesNothing) {
  LandingTargetLink link(LinkConfig{});
  const auto got = frames_of(link.heartbeat(Instant{}));
  ASSERT_EQ(got.size(), 1u);
  const auto hb = std::get<mav::Heartbeat>(*mav::message_of(got[0]));
  EXPECT_EQ(hb.type, 18);      // MAV_TYPE_ONBOARD_CONTROLLER
  EXPECT_EQ(hb.autopilot, 8);  // MAV_AUTOPILOT_INVALID
  EXPECT_EQ(hb.system_status, 4);
}

std::vector<uint8_t> frame_from(const mav::Message& m, uint8_t system, uint8_t component,
                                const mav::SigningKey* key = nullptr, uint64_t timestamp = 0) {
  std::vector<uint8_t> out;
  mav::append_message(m, 0, system, component, out, key, timestamp);
  return out;
}

TEST(LandingTargetLink, TheAutopilotsTimesyncRequestsAreAnsweredOnTheClockOfTheStamps) {
  LandingTargetLink link(LinkConfig{});
  // PX4's request: tc1 0, ts1 its own time.
  const auto reply =
      frames_of(link.receive(frame_from(mav::Timesync{0, 777, 0, 0}, 1, 1), Instant{123'000, 0}));
  ASSERT_EQ(reply.size(), 1u);
  const auto ts = std::get<mav::Timesync>(*mav::message_of(reply[0]));
  EXPECT_EQ(ts.tc1, 123'000);  // the steady clock, which the LANDING_TARGETs are stamped on
  EXPECT_EQ(ts.ts1, 777);
  EXPECT_EQ(link.stats().timesync_answered, 1u);
  // Another system's request, a message not used here, our own frame sent back by a router,
  // and bytes that are no frame: nothing answered, all counted.
  EXPECT_TRUE(link.receive(frame_from(mav::Timesync{0, 5, 0, 0}, 2, 1), Instant{}).empty());
  EXPECT_TRUE(link.receive(frame_from(mav::LocalPositionNed{}, 1, 1), Instant{}).empty());
  EXPECT_TRUE(link.receive(frame_from(mav::Timesync{0, 6, 0, 0}, 1, 191), Instant{}).empty());
  const std::vector<uint8_t> noise = {0x01, 0x55, 0xAA, 0x02};
  EXPECT_TRUE(link.receive(noise, Instant{}).empty());
  EXPECT_EQ(link.stats().foreign, 3u);
  EXPECT_EQ(link.stats().timesync_answered, 1u);
  EXPECT_EQ(link.parser_stats().garbage_bytes, 4u);
  EXPECT_TRUE(link.receive(frame_from(mav::Heartbeat{}, 1, 1), Instant{}).empty());
  EXPECT_EQ(link.stats().heartbeats_heard, 1u);
}

TEST(LandingTargetLink, OurRequestsAnsweredGiveTheAutopilotsClock) {
  LandingTargetLink link(LinkConfig{});
  const auto req = frames_of(link.timesync_request(Instant{1'000'000, 0}));
  ASSERT_EQ(req.size(), 1u);
  const auto r = std::get<mav::Timesync>(*mav::message_of(req[0]));
  EXPECT_EQ(r.tc1, 0);
  EXPECT_EQ(r.target_system, 1);
  EXPECT_EQ(r.target_component, 1);
  // The autopilot 5 s ahead, 2 ms each way.
  link.receive(frame_from(mav::Timesync{5'003'000'000, r.ts1, 1, 191}, 1, 1),
               Instant{5'000'000, 0});
  ASSERT_TRUE(link.autopilot_clock().valid());
  EXPECT_NEAR(link.autopilot_clock().offset_ns(), 5'000'000'000, 1);
}

TEST(LandingTargetLink, SignedLinkSignsEveryFrameAndHearsOnlySignedOnes) {
  LinkConfig c;
  mav::SigningKey key;
  key.secret.fill(0x5A);
  key.link_id = 3;
  c.key = key;
  LandingTargetLink link(c);
  const Instant t{1'000, 1'800'000'000'000'000'000};
  auto bytes = link.heartbeat(t);
  const auto second = link.heartbeat(t);  // the same instant: its timestamp still increases
  bytes.insert(bytes.end(), second.begin(), second.end());
  const auto got = frames_of(bytes, key);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(got[0].signature_checked && got[1].signature_checked);
  mav::SigningKey wrong = key;
  wrong.secret[0] ^= 1;
  EXPECT_TRUE(frames_of(bytes, wrong).empty());
  // An unsigned request, and one signed with another key, are not answered.
  EXPECT_TRUE(link.receive(frame_from(mav::Timesync{0, 777, 0, 0}, 1, 1), t).empty());
  EXPECT_TRUE(link.receive(frame_from(mav::Timesync{0, 778, 0, 0}, 1, 1, &wrong, 100), t).empty());
  EXPECT_EQ(link.parser_stats().not_signed, 1u);
  EXPECT_EQ(link.parser_stats().bad_signature, 1u);
  EXPECT_EQ(
      frames_of(link.receive(frame_from(mav::Timesync{0, 779, 0, 0}, 1, 1, &key, 100), t), key)
          .size(),
      1u);
}

TEST(MavlinkParams, ABadOutputOrKeyFileIsAConfigError) {
  common::Config cfg =
      common::Config::from_string("mavlink:\n  output: udp://localhost:1\n", "test");
  EXPECT_THROW(cfg.get(mavlink_param_table()), common::ConfigError);
  common::Config odd_baud =
      common::Config::from_string("mavlink:\n  output: serial:///dev/ttyUSB0:56000\n", "test");
  EXPECT_THROW(odd_baud.get(mavlink_param_table()), common::ConfigError);
  MavlinkConfig m;
  m.signing_key_file = "/nonexistent/alight.key";
  EXPECT_THROW(link_config(m), common::ConfigError);
}

}  // namespace
}  // namespace alight::protocol::mavlink
