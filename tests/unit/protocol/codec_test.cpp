#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "protocol/codec.hpp"
#include "protocol/errors.hpp"
#include "protocol/wire.hpp"
#include "random_messages.hpp"

namespace alight::protocol {
namespace {

Message round_trip(const Message& m, uint32_t seq = 7) {
  const auto bytes = encode_frame(m, seq);
  FrameDecoder d;
  const auto r = d.feed(bytes);
  EXPECT_EQ(r.status, DecodeStatus::kComplete);
  EXPECT_EQ(r.consumed, bytes.size());
  EXPECT_EQ(d.frame().header.sequence, seq);
  EXPECT_EQ(d.frame().header.type, static_cast<uint8_t>(type_of(m)));
  Message out;
  EXPECT_FALSE(decode_message(d.frame(), out));
  return out;
}

TEST(Codec, EveryMessageTypeRoundTripsWithRandomContents) {
  testing::RandomMessages gen(42);
  for (int i = 0; i < 300; ++i) {
    for (const Message& m : {Message(gen.hello()), Message(gen.heartbeat()), Message(gen.image()),
                             Message(gen.target()), Message(gen.telemetry()), Message(gen.command()),
                             Message(gen.ack())}) {
      EXPECT_EQ(round_trip(m, static_cast<uint32_t>(i)), m) << name_of(type_of(m)) << " #" << i;
    }
  }
}

TEST(Codec, ExtremeValuesRoundTrip) {
  ImageFrame f;
  f.capture_time_ns = std::numeric_limits<int64_t>::min();
  f.frame_seq = std::numeric_limits<uint32_t>::max();
  f.width = 4096;
  f.height = 1;
  f.pixels.assign(4096, 0xA1);  // bytes equal to the magic must not confuse anything
  f.p_world_body = {std::numeric_limits<double>::max(), -0.0, std::numeric_limits<double>::denorm_min()};
  EXPECT_EQ(round_trip(f), Message(f));
  Hello h;
  h.drone_id = std::string(64, 'x');
  EXPECT_EQ(round_trip(h), Message(h));
}

TEST(Codec, OverlongStringsAreCutToTheirBoundOnEncode) {
  Hello h;
  h.drone_id = std::string(100, 'd');
  const auto out = std::get<Hello>(round_trip(h));
  EXPECT_EQ(out.drone_id, std::string(64, 'd'));
}

// The platform's pose at the end of a frame: its flag, position and quaternion.
constexpr size_t kTargetPoseBytes = 1 + 3 * 8 + 4 * 8;

std::error_code decode_bytes(MessageType t, const std::vector<uint8_t>& payload) {
  Message out = Heartbeat{1, 2, 3};
  const auto ec = decode_payload(t, payload, out);
  if (ec) {
    // A rejected message leaves the output untouched.
    EXPECT_EQ(out, Message(Heartbeat{1, 2, 3}));
  }
  return ec;
}

std::vector<uint8_t> payload_of(const Message& m) {
  std::vector<uint8_t> p;
  encode_payload(m, p);
  return p;
}

TEST(Codec, TruncatedAndTrailingPayloadsAreRejected) {
  testing::RandomMessages gen(1);
  for (int i = 0; i < 50; ++i) {
    const Message m = gen.any();
    auto p = payload_of(m);
    const auto t = type_of(m);
    // Every strict prefix is too short (strings and pixels carry their own lengths).
    for (size_t cut = 0; cut < p.size(); cut += 1 + p.size() / 40) {
      std::vector<uint8_t> prefix(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(cut));
      const auto ec = decode_bytes(t, prefix);
      EXPECT_EQ(ec, Errc::kTruncated) << name_of(t) << " cut at " << cut << ": " << ec.message();
    }
    p.push_back(0);
    EXPECT_EQ(decode_bytes(t, p), Errc::kTrailingBytes) << name_of(t);
  }
}

TEST(Codec, UnknownTypeIsRejected) {
  EXPECT_EQ(decode_bytes(static_cast<MessageType>(99), {}), Errc::kUnknownType);
  EXPECT_EQ(decode_bytes(static_cast<MessageType>(0), {}), Errc::kUnknownType);
}

TEST(Codec, OutOfRangeFieldsAreRejected) {
  auto hello = payload_of(Hello{});
  hello[0] = 9;  // role
  EXPECT_EQ(decode_bytes(MessageType::kHello, hello), Errc::kBadField);

  auto cmd = payload_of(Command{1, CommandKind::kKill, ""});
  cmd[4] = 0;  // kind
  EXPECT_EQ(decode_bytes(MessageType::kCommand, cmd), Errc::kBadField);

  auto ts = payload_of(TargetState{});
  ts[12] = 2;  // detected must be 0 or 1
  EXPECT_EQ(decode_bytes(MessageType::kTargetState, ts), Errc::kBadField);
  ts[12] = 0;
  ts[14] = 4;  // marker_used
  EXPECT_EQ(decode_bytes(MessageType::kTargetState, ts), Errc::kBadField);

  // A string length beyond the field's bound (64) though the bytes are there.
  std::vector<uint8_t> p = {1, kProtocolVersion, 65};
  p.insert(p.end(), 65, 'a');
  p.insert(p.end(), {0, 0});
  EXPECT_EQ(decode_bytes(MessageType::kHello, p), Errc::kBadField);

  EXPECT_EQ(decode_bytes(MessageType::kHeartbeat, payload_of(Heartbeat{1, 1, -5})), Errc::kBadField);
}

TEST(Codec, NonFiniteNumbersAreRejected) {
  TargetState t;
  t.predicted[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(decode_bytes(MessageType::kTargetState, payload_of(t)), Errc::kNonFinite);
  ImageFrame f;
  f.width = 2;
  f.height = 1;
  f.pixels = {1, 2};
  f.altitude_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, payload_of(f)), Errc::kNonFinite);
  Telemetry tel;
  tel.battery_v = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(decode_bytes(MessageType::kTelemetry, payload_of(tel)), Errc::kNonFinite);
}

TEST(Codec, ImageConsistencyIsChecked) {
  ImageFrame f;
  f.width = 4;
  f.height = 2;
  f.format = PixelFormat::kGray8;
  f.pixels.assign(8, 0);
  EXPECT_FALSE(decode_bytes(MessageType::kImageFrame, payload_of(f)));
  f.pixels.assign(7, 0);
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, payload_of(f)), Errc::kBadImage);
  f.format = PixelFormat::kUyvy;
  f.pixels.assign(16, 0);
  EXPECT_FALSE(decode_bytes(MessageType::kImageFrame, payload_of(f)));
  f.width = 3;
  f.pixels.assign(12, 0);
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, payload_of(f)), Errc::kBadImage);  // odd UYVY width
  f.width = 0;
  f.pixels.clear();
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, payload_of(f)), Errc::kBadImage);
  f.width = 4;
  f.format = PixelFormat::kJpeg;
  f.pixels = {0xff, 0xd8};
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, payload_of(f)), Errc::kBadImage);

  auto p = payload_of(ImageFrame{});
  p[16] = 7;  // format byte (after i64, u32, u16, u16)
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, p), Errc::kBadField);
}

TEST(Codec, PixelLengthBeyondPayloadIsRejectedBeforeAllocating) {
  ImageFrame f;
  f.width = 2;
  f.height = 1;
  f.pixels = {1, 2};
  auto p = payload_of(f);
  // Overwrite the pixel count (4 bytes before the pixels, which the platform's pose follows)
  // with 4 GiB - 1.
  store_u32(p.data() + p.size() - kTargetPoseBytes - 6, 0xFFFFFFFF);
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, p), Errc::kTruncated);
}

// A version 1 frame, as an older log holds it, ends after its pixels: it reads as version 1,
// without the platform's pose. A version 2 frame without it, cut inside it, or carrying a bad
// one does not read.
TEST(Codec, AFrameWithoutThePlatformsPoseReadsAndABadOneIsRefused) {
  ImageFrame f;
  f.width = 2;
  f.height = 1;
  f.pixels = {1, 2};
  f.pose_valid = true;
  f.target_pose_valid = true;
  f.p_world_target = {1.5, -0.25, -0.15};
  f.q_world_target = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  auto p = payload_of(f);
  ASSERT_GT(p.size(), kTargetPoseBytes);
  EXPECT_EQ(round_trip(f), Message(f));
  Message out;
  auto v1 = p;
  v1.resize(p.size() - kTargetPoseBytes);
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, v1), Errc::kTruncated);
  EXPECT_EQ(decode_payload(MessageType::kImageFrame, p, out, 1),
            make_error_code(Errc::kTrailingBytes));
  ASSERT_FALSE(decode_payload(MessageType::kImageFrame, v1, out, 1));
  const auto& read = std::get<ImageFrame>(out);
  EXPECT_FALSE(read.target_pose_valid);
  EXPECT_EQ(read.pixels, f.pixels);
  EXPECT_TRUE(read.pose_valid);
  for (size_t cut = 1; cut < kTargetPoseBytes; ++cut) {
    auto part = p;
    part.resize(p.size() - cut);
    EXPECT_EQ(decode_bytes(MessageType::kImageFrame, part), Errc::kTruncated) << cut;
  }
  auto longer = p;
  longer.push_back(0);
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, longer), Errc::kTrailingBytes);
  f.q_world_target = Eigen::Quaterniond(1, 1, 0, 0);
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, payload_of(f)), Errc::kBadQuaternion);
  f.target_pose_valid = false;  // no pose: the field is not looked at beyond finiteness
  EXPECT_FALSE(decode_bytes(MessageType::kImageFrame, payload_of(f)));
  f.p_world_target.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, payload_of(f)), Errc::kNonFinite);
}

TEST(Codec, PoseQuaternionMustBeUnit) {
  ImageFrame f;
  f.width = 2;
  f.height = 1;
  f.pixels = {1, 2};
  f.pose_valid = true;
  f.q_world_body = Eigen::Quaterniond(1, 1, 0, 0);
  EXPECT_EQ(decode_bytes(MessageType::kImageFrame, payload_of(f)), Errc::kBadQuaternion);
  f.pose_valid = false;  // no pose: the field is not looked at beyond finiteness
  EXPECT_FALSE(decode_bytes(MessageType::kImageFrame, payload_of(f)));
}

}  // namespace
}  // namespace alight::protocol
