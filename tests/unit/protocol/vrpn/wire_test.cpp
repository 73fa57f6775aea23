#include <gtest/gtest.h>

#include <bit>
#include <map>
#include <random>

#include "protocol/vrpn/client_session.hpp"
#include "protocol/vrpn/wire.hpp"
#include "vrpn_vectors.hpp"

namespace alight::protocol::vrpn {
namespace {

using testing::ExpectedMessage;

uint64_t bits(double d) { return std::bit_cast<uint64_t>(d); }

// A tracker message as the wire layer decodes it, with the ids resolved through the
// descriptions seen so far.
struct Decoded {
  size_t offset;
  Header h;
  std::string sender_name, type_name;
  TrackerPayload t;
  int32_t filler;
};

class Resolver {
 public:
  void on(const Header& h, std::span<const uint8_t> payload, size_t offset, std::vector<Decoded>& out) {
    if (h.type == kSenderDescription || h.type == kTypeDescription) {
      const auto name = parse_description(payload);
      ASSERT_TRUE(name) << "description at " << offset;
      (h.type == kSenderDescription ? senders : types)[h.sender] = *name;
      return;
    }
    if (h.type < 0 || !types.contains(h.type)) return;
    const std::string& tn = types[h.type];
    if (tn != kPosQuatType && tn != kVelocityType && tn != "vrpn_Tracker Acceleration") return;
    const auto t = tn == kPosQuatType ? parse_pos_quat(payload) : parse_velocity(payload);
    ASSERT_TRUE(t);
    const int32_t filler = static_cast<int32_t>((payload[4] << 24) | (payload[5] << 16) | (payload[6] << 8) | payload[7]);
    out.push_back({offset, h, senders[h.sender], tn, *t, filler});
  }
  std::map<int32_t, std::string> senders, types;
};

// Decodes a recorded session with the stream decoder fed in random splits (TCP) and the
// datagram walker (UDP).
std::vector<Decoded> decode_session(const std::string& session, uint32_t seed) {
  const auto tcp = testing::read_bytes(testing::vector_dir(session) + "/tcp_server_to_client.bin");
  std::vector<Decoded> tcp_out, udp_out;
  Resolver ids;
  StreamDecoder d;
  std::mt19937 rng(seed);
  size_t pos = 0, offset = kCookieSize;
  bool cookie = false;
  while (pos < tcp.size()) {
    std::span<const uint8_t> in(tcp.data() + pos, std::min<size_t>(1 + rng() % 200, tcp.size() - pos));
    pos += in.size();
    while (true) {
      const auto r = d.feed(in);
      in = in.subspan(r.consumed);
      EXPECT_NE(r.status, StreamDecoder::Status::kInvalid) << r.error.message();
      if (r.status == StreamDecoder::Status::kInvalid) return {};
      if (r.status == StreamDecoder::Status::kCookie) cookie = true;
      if (r.status == StreamDecoder::Status::kMessage) {
        ids.on(d.header(), d.payload(), offset, tcp_out);
        offset += d.header().wire_size();
      }
      if (r.status == StreamDecoder::Status::kNeedMore && in.empty()) break;
    }
  }
  EXPECT_TRUE(cookie);
  EXPECT_EQ(offset, tcp.size()) << "the stream must end on a message boundary";
  if (!testing::is_udp_session(session)) return tcp_out;
  EXPECT_TRUE(tcp_out.empty()) << "UDP sessions carry their tracker data in datagrams";
  const auto all = testing::read_bytes(testing::vector_dir(session) + "/udp_server_to_client_datagrams_concatenated.bin");
  size_t at = 0;
  for (size_t size : testing::read_datagram_sizes(session)) {
    size_t inner = 0;
    const auto ec = for_each_message(std::span<const uint8_t>(all.data() + at, size),
                                     [&](const Header& h, std::span<const uint8_t> p) {
                                       ids.on(h, p, at + inner, udp_out);
                                       inner += h.wire_size();
                                     });
    EXPECT_FALSE(ec) << ec.message();
    at += size;
  }
  EXPECT_EQ(at, all.size());
  return udp_out;
}

class RecordedSession : public ::testing::TestWithParam<std::string> {};

TEST_P(RecordedSession, EveryTrackerMessageDecodesBitForBit) {
  const auto expected = testing::read_expected(GetParam());
  for (uint32_t seed : {1u, 2u, 3u}) {
    const auto got = decode_session(GetParam(), seed);
    ASSERT_EQ(got.size(), expected.size());
    for (size_t i = 0; i < got.size(); ++i) {
      const Decoded& g = got[i];
      const ExpectedMessage& e = expected[i];
      SCOPED_TRACE(GetParam() + " message at offset " + std::to_string(e.offset));
      EXPECT_EQ(g.offset, e.offset);
      EXPECT_EQ(g.h.sec, e.sec);
      EXPECT_EQ(g.h.usec, e.usec);
      EXPECT_EQ(g.h.sender, e.sender_id);
      EXPECT_EQ(g.sender_name, e.sender_name);
      EXPECT_EQ(g.h.type, e.type_id);
      EXPECT_EQ(g.type_name, e.type_name);
      EXPECT_EQ(g.h.seq, e.seq);
      EXPECT_EQ(g.t.sensor, e.sensor);
      EXPECT_EQ(g.filler, e.pad);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(g.t.vec[k]), bits(e.v[k])) << "vec " << k;
      EXPECT_EQ(bits(g.t.q.x()), bits(e.q[0]));
      EXPECT_EQ(bits(g.t.q.y()), bits(e.q[1]));
      EXPECT_EQ(bits(g.t.q.z()), bits(e.q[2]));
      EXPECT_EQ(bits(g.t.q.w()), bits(e.q[3]));
      if (e.has_dt) {
        EXPECT_EQ(bits(g.t.dt), bits(e.dt));
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Vrpn, RecordedSession, ::testing::ValuesIn(testing::all_sessions()),
                         [](const auto& info) { return info.param.substr(0, 2); });

TEST(VrpnWire, PoseGeneratorValuesMatchTheirFormulas) {
  // Session 04's generator: sensor 0 at (0.125k, -0.5, 1 + 0.0625k), yaw 10k degrees.
  const auto got = decode_session("04_posegen_minimal_tcp_client", 9);
  ASSERT_EQ(got.size(), 36u);
  for (int k = 0; k < 12; ++k) {
    const auto& s0 = got[3 * k].t;
    EXPECT_EQ(s0.vec.x(), 0.125 * k);
    EXPECT_EQ(s0.vec.y(), -0.5);
    EXPECT_EQ(s0.vec.z(), 1 + 0.0625 * k);
    const double half = 5.0 * k * M_PI / 180.0;
    EXPECT_EQ(s0.q.z(), std::sin(half));
    EXPECT_EQ(s0.q.w(), std::cos(half));
    EXPECT_EQ(got[3 * k].h.sec, 1700000000u + k / 10);
    EXPECT_EQ(got[3 * k].h.usec, static_cast<uint32_t>(k % 10) * 100000u);
  }
}

TEST(VrpnWire, CookieIsTheRealOneAndAnyMinorVersionIsAccepted) {
  const auto c = make_cookie();
  const auto recorded = testing::read_bytes(testing::vector_dir("04_posegen_minimal_tcp_client") + "/tcp_client_to_server.bin");
  ASSERT_EQ(recorded.size(), kCookieSize);
  EXPECT_TRUE(std::equal(c.begin(), c.end(), recorded.begin()));
  EXPECT_FALSE(check_cookie(c));
  auto other_minor = c;
  other_minor[14] = '0';
  other_minor[15] = '1';
  EXPECT_FALSE(check_cookie(other_minor));
  auto v8 = c;
  v8[12] = '8';
  EXPECT_EQ(check_cookie(v8), Errc::kUnsupportedVersion);
  auto junk = c;
  junk[0] = 'x';
  EXPECT_EQ(check_cookie(junk), Errc::kBadCookie);
  auto no_digits = c;
  no_digits[13] = 'x';
  EXPECT_EQ(check_cookie(no_digits), Errc::kBadCookie);
}

TEST(VrpnWire, DecoderRejectsBadCookieAndBadLengths) {
  {
    StreamDecoder d;
    std::vector<uint8_t> bad(kCookieSize, 'z');
    EXPECT_EQ(d.feed(bad).error, Errc::kBadCookie);
    EXPECT_EQ(d.feed(bad).status, StreamDecoder::Status::kInvalid);  // stays failed
  }
  for (uint32_t len : {0u, 23u, kMaxLength + 1, 0xFFFFFFFFu}) {
    StreamDecoder d;
    const auto c = make_cookie();
    ASSERT_EQ(d.feed(c).status, StreamDecoder::Status::kCookie);
    std::vector<uint8_t> m;
    append_message(m, 0, 0, 0, 4, 0, {});
    m[0] = static_cast<uint8_t>(len >> 24);
    m[1] = static_cast<uint8_t>(len >> 16);
    m[2] = static_cast<uint8_t>(len >> 8);
    m[3] = static_cast<uint8_t>(len);
    const auto r = d.feed(m);
    EXPECT_EQ(r.status, StreamDecoder::Status::kInvalid) << len;
    EXPECT_EQ(r.error, len < kHeaderSize ? Errc::kLengthTooSmall : Errc::kLengthTooLarge);
  }
}

TEST(VrpnWire, TruncatedMessageWaitsForTheRest) {
  StreamDecoder d;
  d.feed(make_cookie());
  std::vector<uint8_t> m;
  append_message(m, 1, 2, 3, 4, 5, pos_quat_payload({}));
  const auto r1 = d.feed(std::span<const uint8_t>(m).first(50));
  EXPECT_EQ(r1.status, StreamDecoder::Status::kNeedMore);
  const auto r2 = d.feed(std::span<const uint8_t>(m).subspan(50));
  EXPECT_EQ(r2.status, StreamDecoder::Status::kMessage);
  EXPECT_EQ(d.header().seq, 5u);
}

TEST(VrpnWire, DatagramWalkerRejectsTruncationAndBadLengths) {
  std::vector<uint8_t> dg;
  append_message(dg, 0, 0, 1, 4, 0, pos_quat_payload({}));
  int n = 0;
  EXPECT_FALSE(for_each_message(dg, [&](auto&&...) { ++n; }));
  EXPECT_EQ(n, 1);
  std::vector<uint8_t> cut(dg.begin(), dg.begin() + 40);
  EXPECT_EQ(for_each_message(cut, [&](auto&&...) {}), Errc::kTruncatedDatagram);
  std::vector<uint8_t> tiny(dg.begin(), dg.begin() + 10);
  EXPECT_EQ(for_each_message(tiny, [&](auto&&...) {}), Errc::kTruncatedDatagram);
  dg[3] = 8;  // length 8
  EXPECT_EQ(for_each_message(dg, [&](auto&&...) {}), Errc::kLengthTooSmall);
}

TEST(VrpnWire, DescriptionsRoundTripAndMalformedOnesAreRejected) {
  EXPECT_EQ(parse_description(description_payload("Rigid Body 1")), "Rigid Body 1");
  auto p = description_payload("abc");
  p.back() = 'x';  // no NUL
  EXPECT_FALSE(parse_description(p));
  auto q = description_payload("abc");
  q[3] = 200;  // n beyond the payload
  EXPECT_FALSE(parse_description(q));
  EXPECT_FALSE(parse_description(std::vector<uint8_t>{0, 0, 0, 0, 0}));  // n = 0
  EXPECT_EQ(parse_udp_description(udp_description_payload("127.0.0.1")), "127.0.0.1");
  EXPECT_FALSE(parse_udp_description(std::vector<uint8_t>{'1', '2'}));
}

TEST(VrpnWire, TrackerPayloadsRoundTrip) {
  TrackerPayload t;
  t.sensor = 3;
  t.vec = {1.5, -2.25, 1e-300};
  t.q = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  t.dt = 0.01;
  const auto pq = parse_pos_quat(pos_quat_payload(t));
  ASSERT_TRUE(pq);
  EXPECT_EQ(pq->sensor, 3);
  EXPECT_EQ(pq->vec, t.vec);
  EXPECT_EQ(pq->q.coeffs(), t.q.coeffs());
  const auto v = parse_velocity(velocity_payload(t));
  ASSERT_TRUE(v);
  EXPECT_EQ(v->dt, 0.01);
  EXPECT_FALSE(parse_pos_quat(std::vector<uint8_t>(63)));
  EXPECT_FALSE(parse_velocity(std::vector<uint8_t>(64)));
}

}  // namespace
}  // namespace alight::protocol::vrpn
