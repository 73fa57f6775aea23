// The drone's pose from its autopilot's MAVLink stream, on frames that node-mavlink (from the
// npm registry, generated from MAVLink's XML; pinned in tests/tools/package-lock.json) wrote as
// PX4 streams them, so that no byte the pose is read from is of our own encoder. It listens on
// the link that carries the LANDING_TARGETs, as the companion wires it.
#include "protocol/mavlink/autopilot_pose.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../python_reads.hpp"
#include "protocol/mavlink/landing_target_link.hpp"

namespace alight::protocol::mavlink {
namespace {

using nlohmann::json;
namespace mav = protocol::mavlink;

// node-mavlink's frames of the messages; empty (with the failure reported) where it failed.
std::vector<uint8_t> node_writes(const json& messages) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("alight_mavlink_write_" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << messages.dump();
  const std::string out = testing::output_of(
      "node '" + std::string(ALIGHT_SOURCE_DIR) + "/tests/tools/mavlink_write.mjs'", file.string());
  std::filesystem::remove(file);
  std::vector<uint8_t> bytes;
  for (size_t i = 0; i + 1 < out.size(); i += 2) {
    const int v = std::stoi(out.substr(i, 2), nullptr, 16);
    bytes.push_back(static_cast<uint8_t>(v));
  }
  if (out.empty() || out.find_first_not_of("0123456789abcdef") != std::string::npos) {
    ADD_FAILURE() << "node-mavlink: " << out;
    return {};
  }
  return bytes;
}

json attitude(uint32_t ms, const Eigen::Quaterniond& q, int sysid = 1, int compid = 1) {
  return {{"sysid", sysid},
          {"compid", compid},
          {"name", "ATTITUDE_QUATERNION"},
          {"fields",
           {{"time_boot_ms", ms}, {"q1", q.w()}, {"q2", q.x()}, {"q3", q.y()}, {"q4", q.z()}}}};
}

json position(uint32_t ms, const Eigen::Vector3d& p, const Eigen::Vector3d& v, int sysid = 1) {
  return {{"sysid", sysid},
          {"compid", 1},
          {"name", "LOCAL_POSITION_NED"},
          {"fields",
           {{"time_boot_ms", ms},
            {"x", p.x()},
            {"y", p.y()},
            {"z", p.z()},
            {"vx", v.x()},
            {"vy", v.y()},
            {"vz", v.z()}}}};
}

json odometry(uint64_t us, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
              const Eigen::Vector3d& v_body, int frame = 1, int child = 12) {
  return {{"sysid", 1},
          {"compid", 1},
          {"name", "ODOMETRY"},
          {"fields",
           {{"time_usec", std::to_string(us)},
            {"x", p.x()},
            {"y", p.y()},
            {"z", p.z()},
            {"q", {q.w(), q.x(), q.y(), q.z()}},
            {"vx", v_body.x()},
            {"vy", v_body.y()},
            {"vz", v_body.z()},
            {"frame_id", frame},
            {"child_frame_id", child}}}};
}

// The pose input on the companion's link to its autopilot.
struct Listening {
  explicit Listening(const AutopilotPoseConfig& c = {}) : ap(c) {
    link.listen([this](const mav::Frame& f, const mav::Message& m, int64_t now_ns) {
      return ap.on_frame(f, m, now_ns, link.autopilot_clock());
    });
  }
  std::vector<uint8_t> receive(std::span<const uint8_t> bytes, int64_t now_ns) {
    return link.receive(bytes, mav::Instant{now_ns, 0});
  }
  std::vector<uint8_t> timesync_request(int64_t now_ns) {
    return link.timesync_request(mav::Instant{now_ns, 0});
  }
  std::vector<AutopilotPoseSample> take() { return ap.take(); }
  std::optional<AutopilotPoseSample> latest() const { return ap.latest(); }
  bool clock_known() const { return link.autopilot_clock().valid(); }
  const AutopilotPoseStats& stats() const { return ap.stats(); }

  AutopilotPose ap;
  mav::LandingTargetLink link{mav::LinkConfig{}};
};

Eigen::Quaterniond yaw(double rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ()));
}

TEST(AutopilotPose, EachPositionTakesTheAttitudeOfItsInstant) {
  Listening ap;
  // PX4's streams: attitudes at 50 Hz, positions at 30 Hz, each on its own instants.
  const auto bytes = node_writes(json::array({attitude(1000, yaw(0.2)), attitude(1020, yaw(0.4)),
                                              position(1015, {1.5, -0.5, -1.2}, {0.3, 0.1, -0.05}),
                                              attitude(1040, yaw(0.6))}));
  ASSERT_FALSE(bytes.empty());
  ap.receive(bytes, 5'000'000'000);
  const auto poses = ap.take();
  ASSERT_EQ(poses.size(), 1u);
  const auto& s = poses[0];
  EXPECT_NEAR(s.p_world_body.x(), 1.5, 1e-6);
  EXPECT_NEAR(s.p_world_body.y(), -0.5, 1e-6);
  EXPECT_NEAR(s.p_world_body.z(), -1.2, 1e-6);
  EXPECT_NEAR(s.v_world_body.x(), 0.3, 1e-6);
  // Three quarters of the way from 0.2 to 0.4 rad.
  EXPECT_NEAR(2 * std::atan2(s.q_world_body.z(), s.q_world_body.w()), 0.35, 1e-5);
  // No TIMESYNC yet: stamped with its arrival.
  EXPECT_FALSE(ap.clock_known());
  EXPECT_EQ(s.time_ns, 5'000'000'000);
  EXPECT_TRUE(ap.take().empty());
  EXPECT_EQ(ap.latest()->time_ns, 5'000'000'000);
}

TEST(AutopilotPose, OdometryAloneInLocalNedWithItsVelocityInTheBodysAxes) {
  Listening ap;
  ap.receive(
      node_writes(json::array({odometry(2'000'000, {0.5, 0.25, -1}, yaw(M_PI / 2), {1, 0, 0})})),
      7);
  const auto poses = ap.take();
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_NEAR(poses[0].p_world_body.y(), 0.25, 1e-6);
  // Forward in a body turned 90 degrees right is east, the world's y.
  EXPECT_NEAR(poses[0].v_world_body.x(), 0, 1e-6);
  EXPECT_NEAR(poses[0].v_world_body.y(), 1, 1e-6);
  // In a frame other than LOCAL_NED (LOCAL_FRD: 20, no north), or with a velocity frame not
  // known, it is refused.
  ap.receive(node_writes(json::array({odometry(2'100'000, {0, 0, 0}, yaw(0), {0, 0, 0}, 20),
                                      odometry(2'200'000, {0, 0, 0}, yaw(0), {0, 0, 0}, 1, 8)})),
             8);
  EXPECT_TRUE(ap.take().empty());
  EXPECT_EQ(ap.stats().refused, 2u);
}

TEST(AutopilotPose, OnceTimesyncIsAnsweredPosesAreStampedAtTheirInstantOnOurClock) {
  Listening ap;
  // Our request at 10 s on our clock, answered by an autopilot 3 s into its boot; the round
  // trip 2 ms.
  const auto request = ap.timesync_request(10'000'000'000);
  mav::Parser parser(mav::definition);
  int64_t ts1 = 0;
  parser.feed(request, [&](const mav::Frame& f) {
    const auto m = mav::message_of(f);
    ASSERT_TRUE(m && std::holds_alternative<mav::Timesync>(*m));
    ts1 = std::get<mav::Timesync>(*m).ts1;
    EXPECT_EQ(f.system_id, 1);
    EXPECT_EQ(f.component_id, 191);
  });
  ASSERT_EQ(ts1, 10'000'000'000);
  const json answer = {{"sysid", 1},
                       {"compid", 1},
                       {"name", "TIMESYNC"},
                       {"fields",
                        {{"tc1", "3001000000"},
                         {"ts1", std::to_string(ts1)},
                         {"target_system", 1},
                         {"target_component", 191}}}};
  ap.receive(node_writes(json::array({answer})), 10'002'000'000);
  ASSERT_TRUE(ap.clock_known());
  // A position of 3.5 s of its boot: 0.5 s after its answer, which was at 10.001 s of ours.
  ap.receive(
      node_writes(json::array({attitude(3500, yaw(0)), position(3500, {0, 0, -1}, {0, 0, 0})})),
      10'600'000'000);
  const auto poses = ap.take();
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_NEAR(static_cast<double>(poses[0].time_ns), 10.5e9, 1e3);
  // Its own requests are answered, tc1 ours.
  const json its_request = {{"sysid", 1},
                            {"compid", 1},
                            {"name", "TIMESYNC"},
                            {"fields", {{"tc1", "0"}, {"ts1", "3600000000"}}}};
  const auto reply = ap.receive(node_writes(json::array({its_request})), 10'700'000'000);
  int answers = 0;
  parser.feed(reply, [&](const mav::Frame& f) {
    const auto m = mav::message_of(f);
    ASSERT_TRUE(m && std::holds_alternative<mav::Timesync>(*m));
    const auto& ts = std::get<mav::Timesync>(*m);
    EXPECT_EQ(ts.tc1, 10'700'000'000);
    EXPECT_EQ(ts.ts1, 3'600'000'000);
    ++answers;
  });
  EXPECT_EQ(answers, 1);
}

TEST(AutopilotPose, TheLocalFrameTurnedFromTheWorldsIsTurnedBack) {
  AutopilotPoseConfig c;
  c.world_yaw_deg = 90;  // the world's x axis points east in the autopilot's frame
  Listening ap(c);
  ap.receive(node_writes(
                 json::array({attitude(100, yaw(M_PI / 2)), position(100, {0, 2, -1}, {0, 1, 0})})),
             1);
  const auto poses = ap.take();
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_NEAR(poses[0].p_world_body.x(), 2, 1e-6);  // east is the world's x
  EXPECT_NEAR(poses[0].p_world_body.y(), 0, 1e-6);
  EXPECT_NEAR(poses[0].v_world_body.x(), 1, 1e-6);
  EXPECT_NEAR(poses[0].q_world_body.angularDistance(Eigen::Quaterniond::Identity()), 0, 1e-6);
}

TEST(AutopilotPose, OtherSendersBrokenValuesAndLonePositionsAreCountedNotTaken) {
  Listening ap;
  const double nan = std::nan("");
  const auto bytes = node_writes(json::array({
      attitude(1000, yaw(0), 2),                         // another vehicle
      attitude(1000, yaw(0), 1, 190),                    // another component of this one
      position(1000, {0, 0, -1}, {0, 0, 0}),             // no attitude of its own system near it
      attitude(2000, Eigen::Quaterniond(0.5, 0, 0, 0)),  // not a rotation
      attitude(3000, yaw(0)),
      position(3200, {0, 0, -1}, {0, 0, 0}),  // 200 ms from the attitude: too far
  }));
  ASSERT_FALSE(bytes.empty());
  // And bytes that are no frame, and a frame cut short, on the way.
  std::vector<uint8_t> noisy = {0x00, 0x55, 0xfd, 0x1c};
  noisy.insert(noisy.end(), bytes.begin(), bytes.end());
  noisy.insert(noisy.end(), bytes.begin(), bytes.begin() + 7);
  ap.receive(noisy, 1);
  EXPECT_TRUE(ap.take().empty());
  EXPECT_EQ(ap.link.stats().foreign, 2u);
  EXPECT_EQ(ap.stats().unpaired, 2u);
  EXPECT_EQ(ap.stats().refused, 1u);
  EXPECT_GT(ap.link.parser_stats().garbage_bytes, 0u);
  // NaN in a position (PX4's "unknown"), written by our encoder since JSON has no NaN.
  std::vector<uint8_t> ours;
  mav::append_message(mav::AttitudeQuaternion{4000}, 0, 1, 1, ours);
  mav::append_message(mav::LocalPositionNed{4000, static_cast<float>(nan)}, 1, 1, 1, ours);
  ap.receive(ours, 2);
  EXPECT_TRUE(ap.take().empty());
  EXPECT_EQ(ap.stats().refused, 2u);
}

TEST(AutopilotPose, WhileNoPoseComesTheStreamsAreAskedForUntilRefused) {
  Listening ap;
  // Not before request_every_s (2 s) without a pose.
  EXPECT_TRUE(ap.ap.stream_requests(1'000'000'000, 1).empty());
  EXPECT_TRUE(ap.ap.stream_requests(2'900'000'000, 1).empty());
  const auto asked = ap.ap.stream_requests(3'000'000'000, 1);
  ASSERT_EQ(asked.size(), 2u);
  EXPECT_EQ(asked[0].command, 511);     // MAV_CMD_SET_MESSAGE_INTERVAL
  EXPECT_EQ(asked[0].param[0], 32.0f);  // LOCAL_POSITION_NED, every 33333 us
  EXPECT_NEAR(asked[0].param[1], 33333.3f, 0.1f);
  EXPECT_EQ(asked[1].param[0], 31.0f);  // ATTITUDE_QUATERNION, every 20000 us
  EXPECT_EQ(asked[1].param[1], 20000.0f);
  EXPECT_EQ(asked[1].target_system, 1);
  EXPECT_EQ(asked[1].target_component, 1);
  // Then again only after the interval.
  EXPECT_TRUE(ap.ap.stream_requests(4'000'000'000, 1).empty());
  EXPECT_EQ(ap.ap.stream_requests(5'000'000'000, 1).size(), 2u);
  // Poses coming: nothing asked while they do.
  ap.receive(
      node_writes(json::array({attitude(100, yaw(0)), position(100, {0, 0, -1}, {0, 0, 0})})),
      5'500'000'000);
  EXPECT_TRUE(ap.ap.stream_requests(7'400'000'000, 1).empty());
  // Gone again; the autopilot, asked, says it cannot (ArduPilot with the message left out of
  // its build, say): said, and not asked again.
  EXPECT_EQ(ap.ap.stream_requests(7'600'000'000, 1).size(), 2u);
  const json unsupported = {
      {"sysid", 1},
      {"compid", 1},
      {"name", "COMMAND_ACK"},
      {"fields",
       {{"command", 511}, {"result", 3}, {"target_system", 1}, {"target_component", 191}}}};
  const json accepted = {{"sysid", 1},
                         {"compid", 1},
                         {"name", "COMMAND_ACK"},
                         {"fields", {{"command", 511}, {"result", 0}}}};
  ap.receive(node_writes(json::array({accepted, unsupported})), 7'700'000'000);
  EXPECT_EQ(ap.stats().streams_accepted, 1u);
  EXPECT_EQ(ap.ap.refusal(), "MAV_RESULT_UNSUPPORTED");
  EXPECT_TRUE(ap.ap.stream_requests(20'000'000'000, 1).empty());
  EXPECT_EQ(ap.stats().stream_requests, 6u);
}

}  // namespace
}  // namespace alight::protocol::mavlink
