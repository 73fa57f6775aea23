// MAVLink 2 framing and the messages alight speaks, against their definitions: the CRC's check
// value, each field at the offset the definition puts it, trailing zeros cut and restored, and
// a stream of frames with garbage, false starts and foreign messages in it, fed in pieces of
// every size; and the addresses a link to an autopilot is opened on.
#include <gtest/gtest.h>

#include <cstring>
#include <string_view>

#include "protocol/mavlink/frame.hpp"
#include "protocol/mavlink/messages.hpp"
#include "protocol/mavlink/output_address.hpp"
#include "protocol/mavlink/timesync.hpp"

namespace alight::protocol::mavlink {
namespace {

template <typename T>
T at(const std::vector<uint8_t>& p, size_t offset) {
  T v;
  std::memcpy(&v, p.data() + offset, sizeof v);
  return v;
}

TEST(Mavlink, TheCrcIsMcrf4xx) {
  const std::string_view check = "123456789";
  EXPECT_EQ(crc_x25({reinterpret_cast<const uint8_t*>(check.data()), check.size()}), 0x6F91);
}

TEST(Mavlink, EachFieldIsWhereItsDefinitionPutsIt) {
  LandingTarget t;
  t.time_usec = 0x0102030405060708;
  t.angle_x = 0.25f;
  t.angle_y = -0.5f;
  t.distance = 1.5f;
  t.size_x = 0.1f;
  t.size_y = 0.2f;
  t.target_num = 3;
  t.frame = 1;
  t.x = 2.5f;
  t.y = -1.25f;
  t.z = -0.15f;
  t.q = {1, 0, 0, 0.5f};
  t.type = 2;
  t.position_valid = 1;
  const auto p = payload_of(t);
  ASSERT_EQ(p.size(), definition(LandingTarget::kId)->length);
  EXPECT_EQ(at<uint64_t>(p, 0), t.time_usec);
  EXPECT_EQ(at<float>(p, 8), 0.25f);
  EXPECT_EQ(at<float>(p, 12), -0.5f);
  EXPECT_EQ(at<float>(p, 16), 1.5f);
  EXPECT_EQ(at<float>(p, 20), 0.1f);
  EXPECT_EQ(at<float>(p, 24), 0.2f);
  EXPECT_EQ(p[28], 3);
  EXPECT_EQ(p[29], 1);
  EXPECT_EQ(at<float>(p, 30), 2.5f);
  EXPECT_EQ(at<float>(p, 34), -1.25f);
  EXPECT_EQ(at<float>(p, 38), -0.15f);
  EXPECT_EQ(at<float>(p, 54), 0.5f);
  EXPECT_EQ(p[58], 2);
  EXPECT_EQ(p[59], 1);

  Heartbeat h;
  h.custom_mode = 0xA0B0C0D0;
  h.type = 18;  // MAV_TYPE_ONBOARD_CONTROLLER
  h.autopilot = 8;
  h.system_status = 4;
  const auto hp = payload_of(h);
  ASSERT_EQ(hp.size(), 9u);
  EXPECT_EQ(at<uint32_t>(hp, 0), h.custom_mode);
  EXPECT_EQ(std::vector<uint8_t>(hp.begin() + 4, hp.end()), (std::vector<uint8_t>{18, 8, 0, 4, 3}));

  Odometry o;
  o.time_usec = 7;
  o.q = {0.5f, 0.5f, 0.5f, 0.5f};
  o.pose_covariance[20] = 9.f;
  o.velocity_covariance[0] = 4.f;
  o.frame_id = 20;
  o.child_frame_id = 12;
  o.quality = -1;
  const auto op = payload_of(o);
  ASSERT_EQ(op.size(), 233u);
  EXPECT_EQ(at<float>(op, 20), 0.5f);
  EXPECT_EQ(at<float>(op, 60 + 20 * 4), 9.f);
  EXPECT_EQ(at<float>(op, 144), 4.f);
  EXPECT_EQ(op[228], 20);
  EXPECT_EQ(op[229], 12);
  EXPECT_EQ(op[232], 0xFF);

  EXPECT_EQ(payload_of(Timesync{}).size(), 18u);
  EXPECT_EQ(payload_of(AttitudeQuaternion{}).size(), 48u);
  EXPECT_EQ(payload_of(LocalPositionNed{}).size(), 28u);
}

std::vector<Message> some_messages() {
  LandingTarget t;
  t.time_usec = 123456789;
  t.angle_x = 0.05f;
  t.distance = 1.2f;
  t.frame = 1;
  t.x = 0.4f;
  t.position_valid = 1;  // the extensions' last byte non-zero: nothing cut
  LandingTarget short_one;
  short_one.time_usec = 5;  // all zeros after it: cut to 8 bytes
  AttitudeQuaternion a;
  a.time_boot_ms = 1000;
  a.q1 = 0.9f;
  a.q4 = 0.1f;
  a.yawspeed = 0.3f;
  LocalPositionNed l;
  l.time_boot_ms = 1001;
  l.x = 1;
  l.vz = -0.2f;
  Odometry o;
  o.time_usec = 99;
  o.x = 0.1f;
  o.q = {1, 0, 0, 0};
  o.quality = 100;
  Timesync s;
  s.ts1 = -4;
  return {Heartbeat{}, t, short_one, a, l, o, s};
}

TEST(Mavlink, TrailingZerosAreCutAndComeBack) {
  std::vector<uint8_t> bytes;
  LandingTarget t;
  t.time_usec = 5;
  append_message(t, 0, 1, 191, bytes);
  EXPECT_EQ(bytes[1], 1u);  // the payload's length: only the first byte is not zero
  EXPECT_EQ(bytes.size(), kHeaderBytes + 1 + 2);
  Parser parser(definition);
  std::vector<Frame> got;
  parser.feed(bytes, [&](const Frame& f) { got.push_back(f); });
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].payload.size(), 60u);
  EXPECT_EQ(message_of(got[0]), Message(t));
}

TEST(Mavlink, AStreamOfFramesReadsInPiecesOfAnySizePastGarbageAndForeignFrames) {
  std::vector<uint8_t> stream;
  const auto messages = some_messages();
  uint8_t seq = 0;
  std::vector<uint8_t> foreign;  // a message without a definition here (id 253, STATUSTEXT)
  append_frame(253, 83, std::vector<uint8_t>(51, 0x41), 0, 1, 1, foreign);
  for (const auto& m : messages) {
    stream.insert(stream.end(), {0x00, 0xFD, 0x01});  // garbage with a false start in it
    append_message(m, seq++, 42, 191, stream);
    stream.insert(stream.end(), foreign.begin(), foreign.end());
  }
  // A frame cut by a bit flip: counted, skipped, and the next one read.
  std::vector<uint8_t> flipped;
  append_message(messages[1], seq, 42, 191, flipped);
  flipped[kHeaderBytes + 3] ^= 0x10;
  stream.insert(stream.end(), flipped.begin(), flipped.end());
  append_message(messages[0], seq, 42, 191, stream);
  // MAVLink 1 (start byte 0xFE): not read.
  stream.insert(stream.end(), {0xFE, 9, 0, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 3, 0x12, 0x34});
  for (size_t piece = 1; piece <= stream.size(); piece += piece < 16 ? 1 : 37) {
    Parser parser(definition);
    std::vector<Message> got;
    std::vector<Frame> frames;
    for (size_t i = 0; i < stream.size(); i += piece) {
      parser.feed(std::span<const uint8_t>(stream).subspan(i, std::min(piece, stream.size() - i)),
                  [&](const Frame& f) {
                    frames.push_back(f);
                    if (const auto m = message_of(f)) got.push_back(*m);
                  });
    }
    ASSERT_EQ(got.size(), messages.size() + 1) << piece;
    for (size_t k = 0; k < messages.size(); ++k) {
      EXPECT_EQ(got[k], messages[k]) << piece << " #" << k;
      EXPECT_EQ(frames[k].sequence, k);
      EXPECT_EQ(frames[k].system_id, 42);
      EXPECT_EQ(frames[k].component_id, 191);
    }
    // Each foreign frame at least once (a start byte in its CRC would count again).
    EXPECT_GE(parser.stats().unknown, messages.size()) << piece;
    EXPECT_EQ(parser.stats().bad_crc, 1u) << piece;
    EXPECT_GT(parser.stats().garbage_bytes, 0u);
  }
}

TEST(Mavlink, TheSigningTimestampCountsTenMicrosecondsFrom2015) {
  EXPECT_EQ(signing_timestamp(1'420'070'400'000'000'000), 0u);
  EXPECT_EQ(signing_timestamp(1'420'070'401'000'010'000), 100'001u);
  EXPECT_EQ(signing_timestamp(0), 0u);  // before 2015: not below 0
}

// With a key, a parser takes only frames signed with it, each link's timestamps increasing: an
// unsigned frame, one signed with another key, one altered after signing (its CRC made right
// again, so only the signature tells) and a replay are counted and dropped, and the next good
// frame is read. Without a key, signed frames are read.
TEST(Mavlink, WithAKeyOnlyFramesSignedWithItAreTakenAndReplaysAreNot) {
  SigningKey key, other;
  key.secret.fill(0x5a);
  key.link_id = 2;
  other.secret.fill(0x5b);
  const LocalPositionNed l{10, 1, 2, 3, 0, 0, 0};
  std::vector<uint8_t> good, unsigned_frame, foreign_key, later;
  append_message(l, 0, 1, 1, good, &key, 1000);
  append_message(l, 1, 1, 1, unsigned_frame);
  append_message(l, 2, 1, 1, foreign_key, &other, 1001);
  std::vector<uint8_t> altered = good;
  const size_t length = altered[1];
  altered[kHeaderBytes + 4] ^= 0x01;
  const uint8_t extra = definition(LocalPositionNed::kId)->crc_extra;
  const uint16_t crc =
      crc_x25(std::span<const uint8_t>(&extra, 1),
              crc_x25(std::span<const uint8_t>(altered).subspan(1, kHeaderBytes - 1 + length)));
  altered[kHeaderBytes + length] = static_cast<uint8_t>(crc);
  altered[kHeaderBytes + length + 1] = static_cast<uint8_t>(crc >> 8);
  append_message(l, 3, 1, 1, later, &key, 1002);
  std::vector<uint8_t> stream;
  for (const auto* b : {&good, &unsigned_frame, &foreign_key, &altered, &good, &later}) {
    stream.insert(stream.end(), b->begin(), b->end());
  }
  Parser checking(definition, key);
  std::vector<Frame> got;
  checking.feed(stream, [&](const Frame& f) { got.push_back(f); });
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].sequence, 0);
  EXPECT_EQ(got[1].sequence, 3);
  EXPECT_TRUE(got[0].signature_checked && got[1].signature_checked);
  EXPECT_EQ(checking.stats().not_signed, 1u);
  EXPECT_EQ(checking.stats().bad_signature, 2u);
  EXPECT_EQ(checking.stats().replayed, 1u);
  Parser trusting(definition);
  int n = 0;
  trusting.feed(good, [&](const Frame& f) {
    ++n;
    EXPECT_FALSE(f.signature_checked);
    EXPECT_EQ(message_of(f), Message(l));
  });
  EXPECT_EQ(n, 1);
}

// TIMESYNC against an autopilot whose clock runs 5 s ahead: answers to our requests over a link
// whose delays vary (the fastest round trip symmetric) give the offset to within a microsecond;
// the autopilot's own requests are answered with our time; answers that are another
// component's, addressed elsewhere, unasked for or repeated give no sample.
TEST(Mavlink, TimesyncFindsTheAutopilotsClockAndAnswersItsRequests) {
  constexpr int64_t kAhead = 5'000'000'000, kMs = 1'000'000;
  TimesyncExchange ts(7, 191);
  int64_t now = 1'000 * kMs;
  const std::array<std::pair<int64_t, int64_t>, 5> delays = {{{3 * kMs, 1 * kMs},
                                                              {2 * kMs, 6 * kMs},
                                                              {1 * kMs, 1 * kMs},
                                                              {4 * kMs, 2 * kMs},
                                                              {1 * kMs, 5 * kMs}}};
  for (const auto& [out, back] : delays) {
    const Timesync req = ts.request(now, 1, 1);
    EXPECT_EQ(req.tc1, 0);
    EXPECT_EQ(req.ts1, now);
    const Timesync answer{now + out + kAhead, req.ts1, 7, 191};
    EXPECT_FALSE(ts.receive(answer, 1, 1, now + out + back));
    EXPECT_FALSE(
        ts.receive(answer, 1, 1, now + out + back + kMs));  // the same again: no second sample
    now += 100 * kMs;
  }
  EXPECT_EQ(ts.samples(), delays.size());
  EXPECT_EQ(ts.clock().offset_ns(), kAhead);
  EXPECT_EQ(ts.clock().best_rtt_ns(), 2 * kMs);

  const Timesync theirs{0, 123'456, 0, 0};
  const auto reply = ts.receive(theirs, 1, 1, now);
  ASSERT_TRUE(reply);
  EXPECT_EQ(*reply, (Timesync{now, 123'456, 1, 1}));

  const Timesync req = ts.request(now, 1, 1);
  EXPECT_FALSE(
      ts.receive(Timesync{now + kAhead, req.ts1 + 1, 7, 191}, 1, 1, now + kMs));  // not our request
  EXPECT_FALSE(
      ts.receive(Timesync{now + kAhead, req.ts1, 8, 0}, 1, 1, now + kMs));  // for another system
  EXPECT_FALSE(
      ts.receive(Timesync{now + kAhead, req.ts1, 7, 190}, 1, 1, now + kMs));  // another component
  EXPECT_EQ(ts.samples(), delays.size());
  EXPECT_FALSE(
      ts.receive(Timesync{now + kAhead, req.ts1, 0, 0}, 1, 1, now + 2 * kMs));  // an older sender's
  EXPECT_EQ(ts.samples(), delays.size() + 1);
}

TEST(Mavlink, AFalseStartLongerThanItsMessageIsSkipped) {
  std::vector<uint8_t> stream = {0xFD, 200, 0, 0, 0, 1, 1, 0, 0, 0};  // a HEARTBEAT of 200 bytes
  append_message(Heartbeat{}, 1, 1, 1, stream);
  Parser parser(definition);
  int n = 0;
  parser.feed(stream, [&](const Frame&) { ++n; });
  EXPECT_EQ(n, 1);
  EXPECT_EQ(parser.stats().too_long, 1u);
}

TEST(OutputAddress, UdpOrASerialDeviceAtAStandardRate) {
  EXPECT_EQ(parse_output("udp://127.0.0.1:14540"), OutputAddress(UdpAddress{"127.0.0.1", 14540}));
  EXPECT_EQ(parse_output("udp://::1:14550"), OutputAddress(UdpAddress{"::1", 14550}));
  EXPECT_EQ(parse_output("serial:///dev/ttyUSB0:57600"),
            OutputAddress(SerialAddress{"/dev/ttyUSB0", 57600}));
  EXPECT_EQ(parse_output("serial:///dev/serial/by-id/usb-3DR_Radio:921600"),
            OutputAddress(SerialAddress{"/dev/serial/by-id/usb-3DR_Radio", 921600}));
  for (const char* bad :
       {"", "127.0.0.1:14540", "udp://", "udp://:14540", "udp://localhost:14540", "udp://127.0.0.1",
        "udp://127.0.0.1:0", "udp://127.0.0.1:70000", "udp://127.0.0.1:14x", "tcp://127.0.0.1:5760",
        "serial:///dev/ttyUSB0", "serial://dev/ttyUSB0:57600", "serial:///dev/ttyUSB0:57601",
        "serial:///dev/ttyUSB0:", "serial://:57600", "serial:///:57600"}) {
    EXPECT_FALSE(parse_output(bad)) << bad;
  }
}

}  // namespace
}  // namespace alight::protocol::mavlink
