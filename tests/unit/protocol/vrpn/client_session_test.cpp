#include <gtest/gtest.h>

#include <limits>
#include <numbers>

#include "common/quaternion.hpp"
#include "protocol/vrpn/client_session.hpp"
#include "vrpn_vectors.hpp"

namespace alight::protocol::vrpn {
namespace {

// Runs a recorded TCP session's server-to-client bytes through a ClientSession.
std::vector<BodyPose> run(const std::string& session, ClientSession& s) {
  const auto bytes = testing::read_bytes(testing::vector_dir(session) + "/tcp_server_to_client.bin");
  StreamDecoder d;
  std::vector<BodyPose> out;
  std::span<const uint8_t> in(bytes);
  int64_t now = 0;
  while (true) {
    const auto r = d.feed(in);
    in = in.subspan(r.consumed);
    if (r.status == StreamDecoder::Status::kMessage) {
      if (auto p = s.on_message(d.header(), d.payload(), now += 1000)) out.push_back(*p);
    }
    if (r.status == StreamDecoder::Status::kInvalid) ADD_FAILURE() << r.error.message();
    if (r.status == StreamDecoder::Status::kNeedMore && in.empty()) break;
  }
  return out;
}

TEST(VrpnClientSession, PicksOutTheConfiguredBodies) {
  ClientSession s({{"Tracker0", 0}, {"Tracker0", 1}}, *axis_preset("ned"));
  const auto poses = run("04_posegen_minimal_tcp_client", s);
  ASSERT_EQ(poses.size(), 24u);
  for (int k = 0; k < 12; ++k) {
    const BodyPose& p0 = poses[2 * k];
    const BodyPose& p1 = poses[2 * k + 1];
    EXPECT_EQ(p0.body, 0u);
    EXPECT_EQ(p1.body, 1u);
    EXPECT_NEAR(p0.p_world.x(), 0.125 * k, 1e-15);
    EXPECT_NEAR(p1.p_world.x(), 0.125 * k + 1, 1e-15);
    EXPECT_NEAR(common::yaw_of(p0.q_world_body), 10.0 * k * std::numbers::pi / 180, 1e-12);
    EXPECT_NEAR(p1.q_world_body.x(), 0.18257418583505536, 1e-15);
    EXPECT_NEAR(p0.server_time_s, 1700000000.0 + 0.1 * k, 1e-6);
  }
  // Sensor 0 gets the server's velocity from the second frame on; sensor 1 has none from the
  // server, so it is estimated from positions: 0.125 m per 0.1 s in x.
  EXPECT_FALSE(poses[0].velocity_valid);
  EXPECT_TRUE(poses[2].velocity_from_server);
  EXPECT_NEAR(poses[2].v_world.x(), 1.25, 1e-12);
  EXPECT_NEAR(poses[2].v_world.z(), 0.625, 1e-12);
  EXPECT_FALSE(poses[1].velocity_valid);
  for (int k = 1; k < 12; ++k) {
    EXPECT_TRUE(poses[2 * k + 1].velocity_valid);
    EXPECT_FALSE(poses[2 * k + 1].velocity_from_server);
    EXPECT_NEAR(poses[2 * k + 1].v_world.x(), 1.25, 1e-9);
    EXPECT_NEAR(poses[2 * k + 1].v_world.z(), 0.625, 1e-9);
  }
  EXPECT_EQ(s.stats().reports, 24u);
  EXPECT_EQ(s.stats().malformed, 0u);
}

TEST(VrpnClientSession, OtherDevicesAndSensorsAreIgnored) {
  // The real server sends Null0's reports to every client; we asked for Tracker0 sensor 1 only.
  ClientSession s({{"Tracker0", 1}}, *axis_preset("ned"));
  const auto poses = run("01_spin_printdevices_tcp", s);
  const auto expected = testing::read_expected("01_spin_printdevices_tcp");
  size_t sensor1 = 0;
  for (const auto& e : expected) sensor1 += e.sender_name == "Tracker0" && e.sensor == 1 && e.type_name == kPosQuatType;
  EXPECT_EQ(poses.size(), sensor1);
  EXPECT_GT(s.stats().other_devices, 0u);
  EXPECT_GT(s.stats().ignored_types, 0u);  // pongs, text, the tracker's other reports
  for (const auto& p : poses) EXPECT_EQ(p.body, 0u);
}

TEST(VrpnClientSession, NamesWithSpacesAndRedescribedIds) {
  ClientSession s({{"Rigid Body 1", 0}}, *axis_preset("ned"));
  auto msg = [](int32_t sender, int32_t type, std::vector<uint8_t> payload) {
    return std::make_pair(Header{static_cast<uint32_t>(kHeaderSize + payload.size()), 10, 0, sender, type, 0}, payload);
  };
  TrackerPayload t;
  t.vec = {1, 2, 3};
  const std::vector<std::pair<Header, std::vector<uint8_t>>> seq = {
      msg(7, kSenderDescription, description_payload("Rigid Body 1")),
      msg(3, kTypeDescription, description_payload(std::string(kPosQuatType))),
      msg(7, 3, pos_quat_payload(t)),
      // The server re-describes: id 7 now names another device, id 9 is our body.
      msg(7, kSenderDescription, description_payload("Other")),
      msg(9, kSenderDescription, description_payload("Rigid Body 1")),
      msg(7, 3, pos_quat_payload(t)),
      msg(9, 3, pos_quat_payload(t)),
  };
  int n = 0;
  for (const auto& [h, p] : seq) n += s.on_message(h, p, 0).has_value();
  EXPECT_EQ(n, 2);
  EXPECT_EQ(s.stats().other_devices, 1u);
}

TEST(VrpnClientSession, MalformedInputIsCountedAndReported) {
  ClientSession s({{"Tracker0", 0}}, *axis_preset("ned"));
  std::error_code ec;
  auto bad_desc = description_payload("Tracker0");
  bad_desc.back() = 'x';
  EXPECT_FALSE(s.on_message({static_cast<uint32_t>(kHeaderSize + bad_desc.size()), 0, 0, 1, kSenderDescription, 0},
                            bad_desc, 0, &ec));
  EXPECT_EQ(ec, Errc::kBadDescription);
  s.on_message({37, 0, 0, 1, kSenderDescription, 0}, description_payload("Tracker0"), 0);
  s.on_message({50, 0, 0, 4, kTypeDescription, 0}, description_payload(std::string(kPosQuatType)), 0);
  // A Pos_Quat too short for its type.
  std::vector<uint8_t> short_payload(40);
  EXPECT_FALSE(s.on_message({64, 0, 0, 1, 4, 0}, short_payload, 0, &ec));
  EXPECT_EQ(ec, Errc::kBadPayload);
  // A sender id nobody described, and a type id nobody described.
  EXPECT_FALSE(s.on_message({88, 0, 0, 42, 4, 0}, pos_quat_payload({}), 0));
  EXPECT_FALSE(s.on_message({88, 0, 0, 1, 99, 0}, pos_quat_payload({}), 0));
  // A zero quaternion.
  TrackerPayload zero;
  zero.q = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_FALSE(s.on_message({88, 0, 0, 1, 4, 0}, pos_quat_payload(zero), 0, &ec));
  EXPECT_EQ(s.stats().unknown_sender, 1u);
  EXPECT_EQ(s.stats().unknown_type, 1u);
  EXPECT_EQ(s.stats().malformed, 3u);
  // A quaternion far from unit (its square overflows: normalised, it was zero), a position
  // past any lab: both found by the fuzz target.
  TrackerPayload huge_q;
  huge_q.q = Eigen::Quaterniond(1e200, 0, 0, 0);
  EXPECT_FALSE(s.on_message({88, 0, 0, 1, 4, 0}, pos_quat_payload(huge_q), 0, &ec));
  TrackerPayload far;
  far.vec = {1e300, 0, 0};
  EXPECT_FALSE(s.on_message({88, 0, 0, 1, 4, 0}, pos_quat_payload(far), 0, &ec));
  EXPECT_EQ(s.stats().malformed, 5u);
  // And a good one still goes through.
  EXPECT_TRUE(s.on_message({88, 0, 0, 1, 4, 0}, pos_quat_payload({}), 0));
}

// A server (or whoever speaks as one: VRPN has no authentication) that describes thousands
// of long names: the tables stop at VRPN's own bounds, and every name past them is counted.
TEST(VrpnClientSession, NameTablesStopAtVrpnsBounds) {
  ClientSession s({{"Tracker0", 0}}, *axis_preset("ned"));
  std::error_code ec;
  const std::string huge(63000, 'n');
  for (int32_t id = 0; id < 6144; ++id) {
    ec.clear();
    s.on_message({0, 0, 0, id, kSenderDescription, 0}, description_payload(huge + std::to_string(id)), 0, &ec);
    EXPECT_EQ(ec, Errc::kNameBeyondBounds);
  }
  EXPECT_EQ(s.stats().names_dropped, 6144u);
  // Short names fill the table to its bound, and no further; a re-description of a kept id
  // still replaces it.
  for (int32_t id = 0; id < 3000; ++id) {
    ec.clear();
    s.on_message({0, 0, 0, id, kTypeDescription, 0}, description_payload("t" + std::to_string(id)), 0, &ec);
    EXPECT_EQ(static_cast<bool>(ec), id >= static_cast<int32_t>(kMaxIds)) << id;
  }
  EXPECT_EQ(s.stats().names_dropped, 6144u + 1000u);
  ec.clear();
  s.on_message({0, 0, 0, 4, kTypeDescription, 0}, description_payload(std::string(kPosQuatType)), 0, &ec);
  EXPECT_FALSE(ec);
  s.on_message({0, 0, 0, 1, kSenderDescription, 0}, description_payload("Tracker0"), 0, &ec);
  EXPECT_TRUE(s.on_message({88, 0, 0, 1, 4, 0}, pos_quat_payload({}), 0));
  // A name of exactly VRPN's 99 bytes is kept.
  ec.clear();
  s.on_message({0, 0, 0, 2, kSenderDescription, 0}, description_payload(std::string(kMaxNameBytes, 'a')), 0, &ec);
  EXPECT_FALSE(ec);
}

// A non-finite server velocity is rejected where it arrives; before, one NaN went straight
// into the drone's velocity feedback. And a velocity stamped in the future is not taken for
// fresh for ever.
TEST(VrpnClientSession, ServerVelocitiesMustBeFiniteAndNotFromTheFuture) {
  ClientSession s({{"Tracker0", 0}}, *axis_preset("ned"));
  s.on_message({0, 0, 0, 1, kSenderDescription, 0}, description_payload("Tracker0"), 0);
  s.on_message({0, 0, 0, 4, kTypeDescription, 0}, description_payload(std::string(kPosQuatType)), 0);
  s.on_message({0, 0, 0, 5, kTypeDescription, 0}, description_payload(std::string(kVelocityType)), 0);
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    TrackerPayload v;
    v.vec = {0.1, bad, 0};
    std::error_code ec;
    EXPECT_FALSE(s.on_message({0, 100, 0, 1, 5, 0}, velocity_payload(v), 0, &ec));
    EXPECT_EQ(ec, Errc::kValueBeyondBounds);
    const auto pose = s.on_message({0, 100, 0, 1, 4, 0}, pos_quat_payload({}), 0);
    ASSERT_TRUE(pose);
    EXPECT_FALSE(pose->velocity_from_server);
    EXPECT_TRUE(pose->v_world.allFinite());
  }
  TrackerPayload v;
  v.vec = {5, 0, 0};
  s.on_message({0, 4000000000u, 0, 1, 5, 0}, velocity_payload(v), 0);  // stamped 2096
  for (uint32_t sec = 101; sec < 105; ++sec) {
    const auto pose = s.on_message({0, sec, 0, 1, 4, 0}, pos_quat_payload({}), 0);
    ASSERT_TRUE(pose);
    EXPECT_FALSE(pose->velocity_from_server) << sec;
  }
  EXPECT_EQ(s.stats().stale_velocity, 1u);
}

TEST(VrpnAxes, PresetsMapTheLabsAxesOntoForwardRightDown) {
  const auto z_up = *axis_preset("z_up");
  EXPECT_LT((z_up.position({1, 0, 0}) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((z_up.position({0, 1, 0}) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);  // left -> -right
  EXPECT_LT((z_up.position({0, 0, 1}) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);  // up -> -down
  const auto y_up = *axis_preset("y_up", 0.001);  // a server streaming millimetres
  EXPECT_LT((y_up.position({1000, 0, 0}) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((y_up.position({0, 1000, 0}) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_LT((y_up.position({0, 0, 1000}) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  // Turning left about the lab's up axis is a negative yaw in a z-down frame.
  for (const auto& axes : {z_up, y_up}) {
    const Eigen::Vector3d up_mocap = axes.R.conjugate() * Eigen::Vector3d(0, 0, -1);
    const Eigen::Quaterniond left(Eigen::AngleAxisd(0.3, up_mocap));
    EXPECT_NEAR(common::yaw_of(axes.attitude(left)), -0.3, 1e-12);
  }
  EXPECT_FALSE(axis_preset("x_up"));
}

TEST(VrpnBodySpec, Parses) {
  EXPECT_EQ(parse_body_spec("drone"), (BodySpec{"drone", 0}));
  EXPECT_EQ(parse_body_spec("Rigid Body 1@2"), (BodySpec{"Rigid Body 1", 2}));
  EXPECT_FALSE(parse_body_spec(""));
  EXPECT_FALSE(parse_body_spec("@1"));
  EXPECT_FALSE(parse_body_spec("x@"));
  EXPECT_FALSE(parse_body_spec("x@-1"));
  EXPECT_FALSE(parse_body_spec("x@1a"));
}

}  // namespace
}  // namespace alight::protocol::vrpn
