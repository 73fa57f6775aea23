// Every MAVLink message alight writes, read by node-mavlink from the npm registry (pinned in
// tests/tools/package-lock.json; generated from MAVLink's XML definitions, so its offsets and
// CRC_EXTRA bytes are not ours): each frame's CRC checked by its splitter, its header and every
// field compared with what was written. And the other way: a frame node-mavlink's definitions
// reject is rejected by ours too.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../python_reads.hpp"
#include "protocol/mavlink/messages.hpp"

namespace alight::protocol::mavlink {
namespace {

using nlohmann::json;

// node-mavlink's output on the bytes ("exit N: " first where it failed).
std::string node_output(const std::vector<uint8_t>& bytes, const std::string& key_hex = "") {
  const auto file = std::filesystem::temp_directory_path() /
                    ("alight_mavlink_" + std::to_string(::getpid()) + ".bin");
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  const std::string out = testing::output_of(
      "node '" + std::string(ALIGHT_SOURCE_DIR) + "/tests/tools/mavlink_read.mjs' " + key_hex,
      file.string());
  std::filesystem::remove(file);
  return out;
}

json node_reads(const std::vector<uint8_t>& bytes, const std::string& key_hex = "") {
  const std::string out = node_output(bytes, key_hex);
  try {
    return json::parse(out);
  } catch (const json::exception&) {
    ADD_FAILURE() << "node-mavlink: " << out;
    return {};
  }
}

void expect_floats(const json& got, std::initializer_list<float> want, const char* what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  size_t i = 0;
  for (const float w : want) EXPECT_EQ(got[i++].get<float>(), w) << what << "[" << i - 1 << "]";
}

TEST(MavlinkInterop, NodeMavlinkReadsEveryFieldOfEveryMessageWeWrite) {
  Heartbeat h{0x01020304, 18, 8, 0, 4, 3};
  Timesync ts{1'700'000'000'123'456'789, -42, 1, 1};
  AttitudeQuaternion a;
  a.time_boot_ms = 123456;
  a.q1 = 0.5f;
  a.q2 = -0.5f;
  a.q3 = 0.25f;
  a.q4 = 0.625f;
  a.rollspeed = 0.1f;
  a.pitchspeed = -0.2f;
  a.yawspeed = 0.3f;
  a.repr_offset_q = {1, 0, 0, 0.125f};
  LocalPositionNed l{654321, 1.5f, -2.25f, -0.75f, 0.125f, -0.0625f, 0.5f};
  LandingTarget t;
  t.time_usec = 9'007'199'254'740'993;  // past 2^53: a double would not hold it
  t.angle_x = 0.0625f;
  t.angle_y = -0.125f;
  t.distance = 1.25f;
  t.size_x = 0.2f;
  t.size_y = 0.3f;
  t.target_num = 2;
  t.frame = 1;
  t.x = 0.5f;
  t.y = -0.25f;
  t.z = -0.15f;
  t.q = {1, 0, 0, 0.5f};
  t.type = 3;
  t.position_valid = 1;
  Odometry o;
  o.time_usec = 77;
  o.x = 1;
  o.y = 2;
  o.z = -3;
  o.q = {0.5f, 0.5f, 0.5f, 0.5f};
  o.vx = 0.1f;
  o.yawspeed = -0.4f;
  for (size_t i = 0; i < 21; ++i) {
    o.pose_covariance[i] = static_cast<float>(i);
    o.velocity_covariance[i] = -static_cast<float>(i) / 4;
  }
  o.frame_id = 20;
  o.child_frame_id = 12;
  o.reset_counter = 3;
  o.estimator_type = 4;
  o.quality = -1;
  CommandLong c;
  c.param = {31, 20000, -1.5f, 0.25f, 5, 6, 7};
  c.command = 511;
  c.target_system = 1;
  c.target_component = 1;
  c.confirmation = 2;
  CommandAck k{511, 3, 90, -123456, 7, 191};
  const std::vector<Message> sent = {h, ts, a, l, t, o, c, k};
  std::vector<uint8_t> bytes;
  for (size_t k = 0; k < sent.size(); ++k)
    append_message(sent[k], static_cast<uint8_t>(200 + k), 7, 191, bytes);

  const json r = node_reads(bytes);
  ASSERT_TRUE(r.is_object()) << r.dump();
  EXPECT_EQ(r["crcErrors"], 0);
  EXPECT_EQ(r["invalid"], 0);
  ASSERT_EQ(r["frames"].size(), sent.size()) << r.dump();
  for (size_t k = 0; k < sent.size(); ++k) {
    const json& f = r["frames"][k];
    EXPECT_EQ(f["magic"], 0xFD) << k;
    EXPECT_EQ(f["msgid"], id_of(sent[k])) << k;
    EXPECT_EQ(f["seq"], 200 + k);
    EXPECT_EQ(f["sysid"], 7);
    EXPECT_EQ(f["compid"], 191);
    ASSERT_TRUE(f["fields"].is_object()) << f.dump();
  }
  const auto& F = [&](size_t k) -> const json& { return r["frames"][k]["fields"]; };
  EXPECT_EQ(F(0)["custom_mode"], 0x01020304);
  EXPECT_EQ(F(0)["type"], 18);
  EXPECT_EQ(F(0)["autopilot"], 8);
  EXPECT_EQ(F(0)["base_mode"], 0);
  EXPECT_EQ(F(0)["system_status"], 4);
  EXPECT_EQ(F(0)["mavlink_version"], 3);
  EXPECT_EQ(F(1)["tc1"], "1700000000123456789");
  EXPECT_EQ(F(1)["ts1"], "-42");
  EXPECT_EQ(F(1)["target_system"], 1);
  EXPECT_EQ(F(1)["target_component"], 1);
  EXPECT_EQ(F(2)["time_boot_ms"], 123456);
  expect_floats(json::array({F(2)["q1"], F(2)["q2"], F(2)["q3"], F(2)["q4"], F(2)["rollspeed"],
                             F(2)["pitchspeed"], F(2)["yawspeed"]}),
                {0.5f, -0.5f, 0.25f, 0.625f, 0.1f, -0.2f, 0.3f}, "attitude");
  expect_floats(F(2)["repr_offset_q"], {1, 0, 0, 0.125f}, "repr_offset_q");
  EXPECT_EQ(F(3)["time_boot_ms"], 654321);
  expect_floats(json::array({F(3)["x"], F(3)["y"], F(3)["z"], F(3)["vx"], F(3)["vy"], F(3)["vz"]}),
                {1.5f, -2.25f, -0.75f, 0.125f, -0.0625f, 0.5f}, "local position");
  EXPECT_EQ(F(4)["time_usec"], "9007199254740993");
  expect_floats(json::array({F(4)["angle_x"], F(4)["angle_y"], F(4)["distance"], F(4)["size_x"],
                             F(4)["size_y"], F(4)["x"], F(4)["y"], F(4)["z"]}),
                {0.0625f, -0.125f, 1.25f, 0.2f, 0.3f, 0.5f, -0.25f, -0.15f}, "landing target");
  expect_floats(F(4)["q"], {1, 0, 0, 0.5f}, "landing target q");
  EXPECT_EQ(F(4)["target_num"], 2);
  EXPECT_EQ(F(4)["frame"], 1);
  EXPECT_EQ(F(4)["type"], 3);
  EXPECT_EQ(F(4)["position_valid"], 1);
  EXPECT_EQ(F(5)["time_usec"], "77");
  expect_floats(json::array({F(5)["x"], F(5)["y"], F(5)["z"], F(5)["vx"], F(5)["yawspeed"]}),
                {1, 2, -3, 0.1f, -0.4f}, "odometry");
  expect_floats(F(5)["q"], {0.5f, 0.5f, 0.5f, 0.5f}, "odometry q");
  ASSERT_EQ(F(5)["pose_covariance"].size(), 21u);
  for (size_t i = 0; i < 21; ++i) {
    EXPECT_EQ(F(5)["pose_covariance"][i].get<float>(), static_cast<float>(i));
    EXPECT_EQ(F(5)["velocity_covariance"][i].get<float>(), -static_cast<float>(i) / 4);
  }
  EXPECT_EQ(F(5)["frame_id"], 20);
  EXPECT_EQ(F(5)["child_frame_id"], 12);
  EXPECT_EQ(F(5)["reset_counter"], 3);
  EXPECT_EQ(F(5)["estimator_type"], 4);
  EXPECT_EQ(F(5)["quality"], -1);
  expect_floats(json::array({F(6)["param1"], F(6)["param2"], F(6)["param3"], F(6)["param4"],
                             F(6)["param5"], F(6)["param6"], F(6)["param7"]}),
                {31, 20000, -1.5f, 0.25f, 5, 6, 7}, "command_long");
  EXPECT_EQ(F(6)["command"], 511);
  EXPECT_EQ(F(6)["target_system"], 1);
  EXPECT_EQ(F(6)["target_component"], 1);
  EXPECT_EQ(F(6)["confirmation"], 2);
  EXPECT_EQ(F(7)["command"], 511);
  EXPECT_EQ(F(7)["result"], 3);
  EXPECT_EQ(F(7)["progress"], 90);
  EXPECT_EQ(F(7)["result_param2"], -123456);
  EXPECT_EQ(F(7)["target_system"], 7);
  EXPECT_EQ(F(7)["target_component"], 191);
}

// Signed frames: node-mavlink finds each signature right for the key (and wrong for another),
// with the link id and timestamp written.
TEST(MavlinkInterop, NodeMavlinkFindsOurSignaturesRightForTheKey) {
  SigningKey key;
  for (size_t i = 0; i < key.secret.size(); ++i) key.secret[i] = static_cast<uint8_t>(17 * i + 3);
  key.link_id = 5;
  static const char* digits = "0123456789abcdef";
  std::string hex, other;
  for (const uint8_t b : key.secret) {
    hex += digits[b >> 4];
    hex += digits[b & 15];
    other += digits[(b >> 4) ^ 1];
    other += digits[b & 15];
  }
  LandingTarget t;
  t.time_usec = 42;
  t.distance = 1.5f;
  std::vector<uint8_t> bytes;
  const uint64_t stamp = signing_timestamp(1'797'182'180'123'456'789);
  append_message(Heartbeat{}, 0, 7, 191, bytes, &key, stamp);
  append_message(t, 1, 7, 191, bytes, &key, stamp + 1);
  const json r = node_reads(bytes, hex);
  ASSERT_TRUE(r.is_object()) << r.dump();
  ASSERT_EQ(r["frames"].size(), 2u) << r.dump();
  for (size_t k = 0; k < 2; ++k) {
    const json& f = r["frames"][k];
    EXPECT_EQ(f["incompatibilityFlags"], 1);
    EXPECT_EQ(f["linkId"], 5);
    EXPECT_EQ(f["timestamp"].get<uint64_t>(), stamp + k);
    EXPECT_EQ(f["signatureMatches"], true) << f.dump();
  }
  EXPECT_EQ(r["frames"][1]["fields"]["distance"].get<float>(), 1.5f);
  const json wrong = node_reads(bytes, other);
  ASSERT_TRUE(wrong.is_object()) << wrong.dump();
  EXPECT_EQ(wrong["frames"][0]["signatureMatches"], false);
}

// A frame whose CRC is off by one bit is what node-mavlink's splitter rejects too.
TEST(MavlinkInterop, AFrameWithABadCrcIsRejectedByNodeMavlinkAsByUs) {
  std::vector<uint8_t> bytes;
  append_message(Heartbeat{}, 0, 1, 1, bytes);
  bytes[bytes.size() - 1] ^= 0x01;
  const std::string out = node_output(bytes);
  EXPECT_EQ(out.rfind("exit ", 0), 0u) << out;
  EXPECT_NE(out.find("\"frames\":[]"), std::string::npos) << out;
  EXPECT_NE(out.find("\"crcErrors\":1"), std::string::npos) << out;
  Parser parser(definition);
  int n = 0;
  parser.feed(bytes, [&](const Frame&) { ++n; });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(parser.stats().bad_crc, 1u);
}

}  // namespace
}  // namespace alight::protocol::mavlink
